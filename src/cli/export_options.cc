#include "export_options.h"

#include "gaitlift/core/text.h"
#include "gaitlift/exporters/bvh_exporter.h"
#include "gaitlift/exporters/gltf_exporter.h"
#include "gaitlift/io/tracks_csv.h"
#include "gaitlift/retarget/retargeter.h"

namespace gaitlift::cli {

void AddExportOptions(CLI::App* sub, ExportArgs* a) {
  sub->add_option("-o,--output", a->outputs, "Clip to write: .bvh, .glb or .gltf (+.bin); repeat for several")
      ->required();
  sub->add_option("--joints-out", a->joints_out, "Also write the joints of the exported skeleton (joints CSV)");
  sub->add_option("--skeleton", a->skeleton, "Avatar joint names: mixamo (Hips, LeftUpLeg, ...), mixamorig "
                                             "(mixamorig:Hips; '_' in BVH) or cmu (root, lfemur, ...)")
      ->capture_default_str();
  sub->add_option("--bvh-units", a->bvh_units, "BVH units: m (Blender's default scale) or cm")
      ->check(CLI::IsMember({"m", "cm"}))
      ->capture_default_str();
  sub->add_option("--bvh-order", a->bvh_order, "BVH rotation order for every joint")->capture_default_str();
  sub->add_flag("--arm-swing", a->arm_swing, "Swing the arms counter to the legs (default: arms hang still)");
  sub->add_flag("--no-mesh", a->no_mesh, "glTF: skeleton and animation only, no mannequin mesh");
}

Status CheckExportPaths(const ExportArgs& a, const std::vector<std::string>& inputs) {
  std::vector<std::string> seen = inputs;
  for (const std::string& o : a.outputs) {
    const std::string l = ToLower(o);
    if (!EndsWith(l, ".bvh") && !EndsWith(l, ".glb") && !EndsWith(l, ".gltf")) {
      return InvalidArgument("-o " + o + ": unknown file type; expected a name ending in .bvh, .glb or .gltf");
    }
    GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(o, seen, "-o"));
    for (const std::string& s : seen) {
      if (s == o) return InvalidArgument("-o " + o + ": named twice");
    }
    seen.push_back(o);
  }
  if (!a.joints_out.empty()) GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(a.joints_out, seen, "--joints-out"));
  if (a.skeleton != "mixamo" && a.skeleton != "mixamorig" && a.skeleton != "cmu") {
    return InvalidArgument("--skeleton: '" + a.skeleton +
                           "' is not a preset (mixamo, mixamorig, cmu); retargeting onto skeleton files is not "
                           "available yet");
  }
  return Status::Ok();
}

StatusOr<std::vector<PendingFile>> BuildExports(const JointTrajectories3d& joints, const ExportArgs& a,
                                                std::ostream& out, bool quiet) {
  GAITLIFT_ASSIGN_OR_RETURN(retarget::NamePreset preset, retarget::ParseNamePreset(a.skeleton));
  GAITLIFT_ASSIGN_OR_RETURN(retarget::BodyDimensions body, retarget::MeasureBody(joints));
  const retarget::Avatar avatar = retarget::MakeDefaultAvatar(body, preset);
  retarget::RetargetOptions ro;
  ro.arm_swing = a.arm_swing;
  retarget::RetargetReport rr;
  GAITLIFT_ASSIGN_OR_RETURN(anim::AnimationClip clip, retarget::RetargetToAvatar(joints, avatar, ro, &rr));
  std::vector<PendingFile> files;
  for (const std::string& o : a.outputs) {
    if (EndsWith(ToLower(o), ".bvh")) {
      exporters::BvhExportOptions bo;
      bo.units_per_metre = a.bvh_units == "cm" ? 100.0 : 1.0;
      bo.rotation_order = a.bvh_order;
      GAITLIFT_ASSIGN_OR_RETURN(std::string text, exporters::FormatBvh(avatar.skeleton, clip, bo));
      files.push_back({o, text});
    } else {
      exporters::GltfExportOptions go;
      go.mannequin = !a.no_mesh;
      GAITLIFT_ASSIGN_OR_RETURN(std::vector<PendingFile> g, exporters::FormatGltf(avatar.skeleton, clip, o, go));
      files.insert(files.end(), g.begin(), g.end());
    }
  }
  if (!a.joints_out.empty()) {
    files.push_back({a.joints_out, io::FormatJointsCsv(retarget::AvatarJoints(avatar, clip, joints))});
  }
  if (!quiet) {
    out << "retarget: " << clip.num_frames() << " frames at " << FormatFixed(1.0 / clip.frame_time_s, 3)
        << " fps onto a " << avatar.skeleton.joints.size() << "-joint " << a.skeleton << " avatar (thigh "
        << FormatFixed(body.thigh_m, 3) << ", shank " << FormatFixed(body.shank_m, 3) << ", pelvis "
        << FormatFixed(2 * body.half_pelvis_m, 3) << (joints.normalised ? " leg lengths" : " m")
        << "); joints within " << FormatFixed(rr.max_joint_error_m * 1000.0, 2)
        << (joints.normalised ? " thousandths of the leg" : " mm") << " of the input\n";
    for (const std::string& w : rr.warnings) out << "  warning: " << w << "\n";
  }
  return files;
}

}  // namespace gaitlift::cli
