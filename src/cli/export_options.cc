#include "export_options.h"

#include <filesystem>

#include "gaitlift/core/text.h"
#include "gaitlift/exporters/bvh_exporter.h"
#include "gaitlift/exporters/gltf_exporter.h"
#include "gaitlift/exporters/gltf_rig.h"
#include "gaitlift/io/tracks_csv.h"
#include "gaitlift/retarget/retargeter.h"
#include "skeleton_plugin.h"

namespace gaitlift::cli {

void AddExportOptions(CLI::App* sub, ExportArgs* a) {
  sub->add_option("-o,--output", a->outputs, "Clip to write: .bvh, .glb or .gltf (+.bin); repeat for several")
      ->required();
  sub->add_option("--joints-out", a->joints_out, "Also write the joints of the exported skeleton (joints CSV)");
  sub->add_option("--skeleton", a->skeleton, "The avatar: a preset of gaitlift's own biped by joint names, mixamo "
                                             "(Hips, LeftUpLeg, ...), mixamorig (mixamorig:Hips; '_' in BVH) or cmu (root, "
                                             "lfemur, ...); or a rig file (.glb .gltf .bvh .fbx .dae) to drive")
      ->capture_default_str();
  sub->add_option("--skeleton-map", a->skeleton_map, "Rig file: its joints for LHip,LKnee,LAnkle,LToe,RHip,... when "
                                                     "the names are not known, e.g. LHip=thigh_l,LKnee=calf_l");
  sub->add_option("--bvh-units", a->bvh_units, "BVH units: m (Blender's default scale) or cm")
      ->check(CLI::IsMember({"m", "cm"}))
      ->capture_default_str();
  sub->add_option("--bvh-order", a->bvh_order, "BVH rotation order for every joint")->capture_default_str();
  sub->add_flag("--arm-swing", a->arm_swing, "Swing the arms counter to the legs (default: arms hang still)");
  sub->add_flag("--no-mesh", a->no_mesh, "glTF: skeleton and animation only, no mannequin mesh");
  sub->add_option("--clip-name", a->clip_name,
                  "glTF: the animation's name (default: gaitlift on a rig file, walk "
                  "on gaitlift's own avatar); a rig's clip of that name is replaced");
  sub->add_flag("--replace-clips", a->replace_clips,
                "glTF rig file: drop the rig's own animations (default: keep them)");
}

Status CheckExportPaths(const ExportArgs& a, const std::vector<std::string>& inputs) {
  for (const std::string& o : a.outputs) {
    const std::string l = ToLower(o);
    if (!EndsWith(l, ".bvh") && !EndsWith(l, ".glb") && !EndsWith(l, ".gltf")) {
      return InvalidArgument("-o " + o + ": unknown file type; expected a name ending in .bvh, .glb or .gltf");
    }
    for (const std::string& s : a.outputs) {
      if (&s == &o) break;
      if (SamePath(s, o)) return InvalidArgument("-o " + o + ": named twice");
    }
    GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(o, inputs, "-o"));
  }
  if (!a.joints_out.empty()) {
    for (const std::string& o : a.outputs) {
      if (SamePath(o, a.joints_out)) {
        return InvalidArgument("--joints-out " + a.joints_out + ": is also an -o output; choose another path");
      }
    }
    GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(a.joints_out, inputs, "--joints-out"));
  }
  if (a.skeleton != "mixamo" && a.skeleton != "mixamorig" && a.skeleton != "cmu") {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(a.skeleton, ec)) {
      return InvalidArgument("--skeleton: '" + a.skeleton + "' is neither a preset (mixamo, mixamorig, cmu) nor a rig file");
    }
  }
  return Status::Ok();
}

namespace {

// Writes every output of a retargeted clip on `skeleton`.
StatusOr<std::vector<PendingFile>> Write(const anim::Skeleton& skeleton, const anim::AnimationClip& clip,
                                         const ExportArgs& a, const std::vector<std::array<bool, 2>>& contact) {
  std::vector<PendingFile> files;
  for (const std::string& o : a.outputs) {
    if (EndsWith(ToLower(o), ".bvh")) {
      exporters::BvhExportOptions bo;
      bo.units_per_metre = a.bvh_units == "cm" ? 100.0 : 1.0;
      bo.rotation_order = a.bvh_order;
      bo.threads = a.threads;
      GAITLIFT_ASSIGN_OR_RETURN(std::string text, exporters::FormatBvh(skeleton, clip, bo));
      files.push_back({o, std::move(text)});
    } else {
      exporters::GltfExportOptions go;
      go.mannequin = !a.no_mesh;
      if (!a.clip_name.empty()) go.clip_name = a.clip_name;
      go.contact = contact;
      GAITLIFT_ASSIGN_OR_RETURN(std::vector<PendingFile> g, exporters::FormatGltf(skeleton, clip, o, go));
      files.insert(files.end(), g.begin(), g.end());
    }
  }
  return files;
}

// The joints CSV of a rig's hip, knee, ankle and toe joints.
JointTrajectories3d RigJoints(const anim::Skeleton& sk, const retarget::RigMap& m, const anim::AnimationClip& clip,
                              const JointTrajectories3d& like) {
  JointTrajectories3d out;
  out.Resize(clip.num_frames());
  std::vector<Eigen::Isometry3d> w;
  for (size_t f = 0; f < clip.num_frames(); ++f) {
    out.frames[f] = like.frames[f];
    out.times_s[f] = like.times_s[f];
    anim::WorldTransforms(sk, clip, f, &w);
    for (int s = 0; s < 2; ++s) {
      const LegJoints lj = LegOf(static_cast<Side>(s));
      out.has_joint[JointIndex(lj.hip)] = out.has_joint[JointIndex(lj.knee)] = out.has_joint[JointIndex(lj.ankle)] = true;
      out.at(f, lj.hip) = w[m.up_leg[s]].translation();
      out.at(f, lj.knee) = w[m.leg[s]].translation();
      out.at(f, lj.ankle) = m.foot[s] >= 0 ? Eigen::Vector3d(w[m.foot[s]].translation())
                                           : Eigen::Vector3d(w[m.leg[s]] * sk.joints[m.leg[s]].end_offset_m);
      if (m.toe[s] >= 0) {
        out.has_joint[JointIndex(lj.toe)] = true;
        out.at(f, lj.toe) = w[m.toe[s]].translation();
      }
    }
  }
  return out;
}

bool IsGltf(const std::string& path) {
  const std::string l = ToLower(path);
  return EndsWith(l, ".glb") || EndsWith(l, ".gltf");
}

// The rig's own glTF with the walk added: the rig's mesh on the floor, every output written from the rig.
StatusOr<std::vector<PendingFile>> ExportOntoGltfRig(const JointTrajectories3d& joints, const ExportArgs& a,
                                                     std::ostream& out, bool quiet) {
  GAITLIFT_ASSIGN_OR_RETURN(exporters::GltfRig rig, exporters::GltfRig::Load(a.skeleton));
  const anim::Skeleton& sk = rig.skeleton();
  auto map = retarget::MapRig(sk, a.skeleton_map);
  if (!map.ok()) return map.status().WithPrefix(a.skeleton);
  retarget::RetargetReport rr;
  GAITLIFT_ASSIGN_OR_RETURN(anim::AnimationClip clip, retarget::RetargetToRig(joints, sk, *map, &rr));
  // Feet on the floor: the mesh's lowest vertex in the frames with a foot planted (held at one height by the
  // retargeting) goes to y = 0, their median; frames with no foot planted (a flat foot's heel strike) keep their
  // height above it. Without a readable mesh, the bones' own placement stays.
  std::vector<size_t> frames;
  const size_t n = clip.num_frames(), step = std::max<size_t>(1, n / 600);
  for (size_t f = 0; f < n; f += step) frames.push_back(f);
  std::string why;
  std::vector<double> lowest = rig.LowestMeshPoint(clip, frames, &why);
  std::string floor_note;
  if (lowest.empty()) {
    rr.warnings.push_back("the mesh is not put on the floor: " + why + "; the rig's bones are placed as the subject's");
  } else {
    std::vector<double> planted;
    for (size_t i = 0; i < frames.size(); ++i) {
      if (rr.contact[frames[i]][0] || rr.contact[frames[i]][1]) planted.push_back(lowest[i]);
    }
    if (planted.empty()) planted = lowest;
    std::nth_element(planted.begin(), planted.begin() + planted.size() / 2, planted.end());
    const double lift = -planted[planted.size() / 2];
    for (Eigen::Vector3d& t : clip.root_translation_m) t.y() += lift;
    const double low = *std::min_element(lowest.begin(), lowest.end()) + lift;
    floor_note = "; mesh on the floor (raised " + FormatFixed(lift, 3) + ", lowest " + FormatFixed(low, 3) + "; " +
                 Count(static_cast<long long>(rr.locked_runs), "stance phase") + " locked)";
  }
  std::vector<PendingFile> files;
  exporters::GltfRigExportOptions go;
  go.clip_name = a.clip_name.empty() ? "gaitlift" : a.clip_name;
  go.replace_clips = a.replace_clips;
  go.contact = rr.contact;
  for (const std::string& o : a.outputs) {
    if (IsGltf(o)) {
      GAITLIFT_ASSIGN_OR_RETURN(std::vector<PendingFile> g, rig.Format(clip, o, go));
      files.insert(files.end(), g.begin(), g.end());
    } else {
      ExportArgs bvh_only = a;
      bvh_only.outputs = {o};
      GAITLIFT_ASSIGN_OR_RETURN(std::vector<PendingFile> b, Write(sk, clip, bvh_only, rr.contact));
      files.insert(files.end(), b.begin(), b.end());
    }
  }
  if (!a.joints_out.empty()) {
    JointTrajectories3d rig_joints = RigJoints(sk, *map, clip, joints);
    rig_joints.contact = rr.contact;
    files.push_back({a.joints_out, io::FormatJointsCsv(rig_joints)});
  }
  if (!quiet) {
    const exporters::GltfRigContents c = rig.contents();
    out << "retarget: " << Count(static_cast<long long>(clip.num_frames()), "frame") << " onto the " << sk.joints.size()
        << "-joint rig " << a.skeleton << " (thighs " << sk.joints[map->up_leg[0]].name << "/"
        << sk.joints[map->up_leg[1]].name << ", shanks " << sk.joints[map->leg[0]].name << "/"
        << sk.joints[map->leg[1]].name << ", pelvis " << sk.joints[map->pelvis].name
        << (map->ik_foot[0] >= 0 ? ", IK feet " + sk.joints[map->ik_foot[0]].name + "/" +
                                       (map->ik_foot[1] >= 0 ? sk.joints[map->ik_foot[1]].name : std::string("-"))
                                 : std::string())
        << ")" << floor_note << "\n";
    out << "  glTF: the rig's " << (c.meshes == 1 ? std::string("1 mesh") : std::to_string(c.meshes) + " meshes")
        << ", " << Count(static_cast<long long>(c.materials), "material") << ", "
        << Count(static_cast<long long>(c.images), "image") << ", " << Count(static_cast<long long>(c.skins), "skin")
        << " and " << Count(static_cast<long long>(a.replace_clips ? 0 : c.animations), "clip") << " kept; clip '"
        << go.clip_name << "' added\n";
    for (const std::string& w : rr.warnings) out << "  warning: " << w << "\n";
  }
  return files;
}

}  // namespace

StatusOr<std::vector<PendingFile>> BuildExports(const JointTrajectories3d& joints, const ExportArgs& a,
                                                std::ostream& out, bool quiet) {
  if (IsGltf(a.skeleton)) return ExportOntoGltfRig(joints, a, out, quiet);
  if (a.skeleton != "mixamo" && a.skeleton != "mixamorig" && a.skeleton != "cmu") {
    GAITLIFT_ASSIGN_OR_RETURN(anim::Skeleton rig, LoadSkeletonFile(a.skeleton));
    auto map = retarget::MapRig(rig, a.skeleton_map);
    if (!map.ok()) return map.status().WithPrefix(a.skeleton);
    retarget::RetargetReport rr;
    GAITLIFT_ASSIGN_OR_RETURN(anim::AnimationClip clip, retarget::RetargetToRig(joints, rig, *map, &rr));
    GAITLIFT_ASSIGN_OR_RETURN(std::vector<PendingFile> files, Write(rig, clip, a, rr.contact));
    if (!a.joints_out.empty()) {
      JointTrajectories3d rig_joints = RigJoints(rig, *map, clip, joints);
      rig_joints.contact = rr.contact;
      files.push_back({a.joints_out, io::FormatJointsCsv(rig_joints)});
    }
    bool gltf_out = false;
    for (const std::string& o : a.outputs) gltf_out = gltf_out || IsGltf(o);
    if (gltf_out) {
      rr.warnings.push_back(a.skeleton + ": only the skeleton is carried over from a " +
                            std::filesystem::path(a.skeleton).extension().string() +
                            " rig (its meshes, materials and clips are not); the glTF has gaitlift's mannequin on it. "
                            "Export the rig as .glb to keep it whole");
    }
    if (!quiet) {
      out << "retarget: " << Count(static_cast<long long>(clip.num_frames()), "frame") << " onto the "
          << rig.joints.size() << "-joint rig " << a.skeleton << " (thighs " << rig.joints[map->up_leg[0]].name << "/"
          << rig.joints[map->up_leg[1]].name << ", shanks " << rig.joints[map->leg[0]].name << "/"
          << rig.joints[map->leg[1]].name << ", pelvis " << rig.joints[map->pelvis].name << ")\n";
      for (const std::string& w : rr.warnings) out << "  warning: " << w << "\n";
    }
    return files;
  }
  GAITLIFT_ASSIGN_OR_RETURN(retarget::NamePreset preset, retarget::ParseNamePreset(a.skeleton));
  GAITLIFT_ASSIGN_OR_RETURN(retarget::BodyDimensions body, retarget::MeasureBody(joints));
  const retarget::Avatar avatar = retarget::MakeDefaultAvatar(body, preset);
  retarget::RetargetOptions ro;
  ro.arm_swing = a.arm_swing;
  retarget::RetargetReport rr;
  GAITLIFT_ASSIGN_OR_RETURN(anim::AnimationClip clip, retarget::RetargetToAvatar(joints, avatar, ro, &rr));
  GAITLIFT_ASSIGN_OR_RETURN(std::vector<PendingFile> files, Write(avatar.skeleton, clip, a, rr.contact));
  if (!a.joints_out.empty()) {
    JointTrajectories3d avatar_joints = retarget::AvatarJoints(avatar, clip, joints);
    avatar_joints.contact = rr.contact;
    files.push_back({a.joints_out, io::FormatJointsCsv(avatar_joints)});
  }
  if (!quiet) {
    out << "retarget: " << Count(static_cast<long long>(clip.num_frames()), "frame") << " at "
        << FormatFixed(1.0 / clip.frame_time_s, 3) << " fps onto a " << avatar.skeleton.joints.size() << "-joint "
        << a.skeleton << " avatar (thigh " << FormatFixed(body.thigh_m, 3) << ", shank " << FormatFixed(body.shank_m, 3)
        << ", pelvis " << FormatFixed(2 * body.half_pelvis_m, 3) << (joints.normalised ? " leg lengths" : " m")
        << "); joints within " << FormatFixed(rr.max_joint_error_m * 1000.0, 2)
        << (joints.normalised ? " thousandths of the leg" : " mm") << " of the input\n";
    for (const std::string& w : rr.warnings) out << "  warning: " << w << "\n";
  }
  return files;
}

}  // namespace gaitlift::cli
