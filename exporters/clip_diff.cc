#include "gaitlift/exporters/clip_diff.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "gaitlift/anim/rotation.h"
#include "gaitlift/core/text.h"
#include "gaitlift/core/units.h"
#include "gaitlift/exporters/gltf_exporter.h"
#include "gaitlift/io/bvh_document.h"

namespace gaitlift::exporters {
namespace {

enum class Kind { kBvh, kGltf, kUnknown };

Kind KindOf(const std::string& path) {
  const std::string l = ToLower(path);
  if (EndsWith(l, ".bvh")) return Kind::kBvh;
  if (EndsWith(l, ".glb") || EndsWith(l, ".gltf")) return Kind::kGltf;
  return Kind::kUnknown;
}

// A clip as the comparison sees it: joints (name, parent, offset), per frame
// per joint a rotation, per frame per joint position values, world positions.
struct Flat {
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Eigen::Vector3d> offsets;
  long long frames = 0;
  double frame_time_s = 0;
  std::vector<std::vector<Eigen::Matrix3d>> rot;          // [frame][joint]
  std::vector<std::vector<Eigen::Quaterniond>> quat;       // glTF only
  std::vector<std::vector<Eigen::Vector3d>> world;         // [frame][joint]
  // BVH raw channels for naming the offending channel.
  const io::bvh::Document* bvh = nullptr;
  // Position channels: [frame][joint] (translation of the root for glTF).
  std::vector<std::vector<Eigen::Vector3d>> pos;
  std::vector<bool> has_pos;
};

Flat FromBvh(const io::bvh::Document& d) {
  Flat f;
  f.bvh = &d;
  for (const io::bvh::Joint& j : d.joints) {
    f.names.push_back(j.name);
    f.parents.push_back(j.parent);
    f.offsets.push_back(j.offset);
    bool p = false;
    for (io::bvh::Channel c : j.channels) p = p || !io::bvh::IsRotation(c);
    f.has_pos.push_back(p);
  }
  f.frames = d.num_frames;
  f.frame_time_s = d.frame_time_s;
  std::vector<Eigen::Isometry3d> w;
  for (long long fr = 0; fr < d.num_frames; ++fr) {
    std::vector<Eigen::Matrix3d> r;
    std::vector<Eigen::Vector3d> pos;
    for (size_t j = 0; j < d.joints.size(); ++j) {
      r.push_back(io::bvh::ChannelRotation(d, static_cast<int>(j), fr));
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (size_t k = 0; k < d.joints[j].channels.size(); ++k) {
        const io::bvh::Channel c = d.joints[j].channels[k];
        if (!io::bvh::IsRotation(c))
          p[static_cast<int>(c)] = d.value(fr, d.joints[j].first_channel + static_cast<int>(k));
      }
      pos.push_back(p);
    }
    f.rot.push_back(r);
    f.pos.push_back(pos);
    io::bvh::GlobalTransforms(d, fr, io::bvh::PositionReading::kAddToOffset, &w);
    std::vector<Eigen::Vector3d> wp;
    for (const auto& t : w) wp.push_back(t.translation());
    f.world.push_back(wp);
  }
  return f;
}

Flat FromGltf(const GltfClip& g) {
  Flat f;
  for (const anim::SkeletonJoint& j : g.skeleton.joints) {
    f.names.push_back(j.name);
    f.parents.push_back(j.parent);
    f.offsets.push_back(j.rest_offset_m);
    f.has_pos.push_back(j.parent < 0);
  }
  f.frames = static_cast<long long>(g.clip.num_frames());
  f.frame_time_s = g.clip.frame_time_s;
  std::vector<Eigen::Isometry3d> w;
  for (size_t fr = 0; fr < g.clip.num_frames(); ++fr) {
    std::vector<Eigen::Matrix3d> r;
    std::vector<Eigen::Vector3d> pos(g.skeleton.joints.size(), Eigen::Vector3d::Zero());
    for (const Eigen::Quaterniond& q : g.clip.local_rotation[fr]) r.push_back(q.toRotationMatrix());
    pos[0] = g.clip.root_translation_m[fr];
    f.rot.push_back(r);
    f.quat.push_back(g.clip.local_rotation[fr]);
    f.pos.push_back(pos);
    anim::WorldTransforms(g.skeleton, g.clip, fr, &w);
    std::vector<Eigen::Vector3d> wp;
    for (const auto& t : w) wp.push_back(t.translation());
    f.world.push_back(wp);
  }
  return f;
}

StatusOr<Flat> Load(const std::string& path, Kind kind, std::unique_ptr<io::bvh::Document>* keep) {
  if (kind == Kind::kBvh) {
    GAITLIFT_ASSIGN_OR_RETURN(io::bvh::Document d, io::bvh::ReadBvh(path));
    *keep = std::make_unique<io::bvh::Document>(std::move(d));
    return FromBvh(**keep);
  }
  GAITLIFT_ASSIGN_OR_RETURN(GltfClip g, ReadGltfClip(path));
  return FromGltf(g);
}

double AngleDeg(const Flat& a, const Flat& b, long long f, size_t j) {
  if (!a.quat.empty() && !b.quat.empty()) return RadToDeg(anim::RotationAngleBetween(a.quat[f][j], b.quat[f][j]));
  const Eigen::Quaterniond qa(a.rot[f][j]), qb(b.rot[f][j]);
  return RadToDeg(anim::RotationAngleBetween(qa, qb));
}

// The channel of joint j that differs most, when both files write the same channels.
KeyDifference NameRotation(const Flat& a, const Flat& b, long long f, size_t j, double angle) {
  KeyDifference k;
  k.frame = f;
  k.joint = a.names[j];
  k.channel = "rotation";
  k.b = angle;
  k.deviation = angle;
  if (a.bvh && b.bvh && a.bvh->joints[j].channels == b.bvh->joints[j].channels) {
    double worst = -1;
    const auto& ch = a.bvh->joints[j].channels;
    for (size_t c = 0; c < ch.size(); ++c) {
      if (!io::bvh::IsRotation(ch[c])) continue;
      const double va = a.bvh->value(f, a.bvh->joints[j].first_channel + static_cast<int>(c));
      const double vb = b.bvh->value(f, b.bvh->joints[j].first_channel + static_cast<int>(c));
      if (std::abs(va - vb) > worst) {
        worst = std::abs(va - vb);
        k.channel = io::bvh::ChannelName(ch[c]);
        k.a = va;
        k.b = vb;
      }
    }
  }
  return k;
}

}  // namespace

StatusOr<DiffResult> DiffClips(const std::string& pa, const std::string& pb, const DiffOptions& o) {
  if (!(o.tol_pos >= 0) || !(o.tol_rot_deg >= 0)) return InvalidArgument("--tol-pos/--tol-rot: must be >= 0");
  const Kind ka = KindOf(pa), kb = KindOf(pb);
  if (ka == Kind::kUnknown) return InvalidArgument(pa + ": expected a .bvh, .glb or .gltf file");
  if (kb == Kind::kUnknown) return InvalidArgument(pb + ": expected a .bvh, .glb or .gltf file");
  if (ka != kb) return InvalidArgument(pa + " and " + pb + ": compare BVH with BVH and glTF with glTF");
  std::unique_ptr<io::bvh::Document> keep_a, keep_b;
  GAITLIFT_ASSIGN_OR_RETURN(Flat a, Load(pa, ka, &keep_a));
  GAITLIFT_ASSIGN_OR_RETURN(Flat b, Load(pb, kb, &keep_b));
  DiffResult r;
  r.format = ka == Kind::kBvh ? "bvh" : "gltf";
  // Structure.
  if (a.names.size() != b.names.size()) {
    r.structural.push_back("joint counts differ: " + std::to_string(a.names.size()) + " vs " + std::to_string(b.names.size()));
  }
  const size_t J = std::min(a.names.size(), b.names.size());
  for (size_t j = 0; j < J; ++j) {
    if (a.names[j] != b.names[j]) {
      r.structural.push_back("joint " + std::to_string(j) + " is named '" + a.names[j] + "' vs '" + b.names[j] + "'");
    } else if (a.parents[j] != b.parents[j]) {
      r.structural.push_back("joint '" + a.names[j] + "' has another parent");
    } else if ((a.offsets[j] - b.offsets[j]).cwiseAbs().maxCoeff() > o.tol_pos) {
      r.structural.push_back("joint '" + a.names[j] + "': rest offset differs by " +
                             FormatDouble((a.offsets[j] - b.offsets[j]).norm()));
    }
  }
  if (a.frames != b.frames) {
    r.structural.push_back("frame counts differ: " + std::to_string(a.frames) + " vs " + std::to_string(b.frames));
  }
  const double dt_tol = std::max(1e-9, 1e-7 * a.frame_time_s);
  if (std::abs(a.frame_time_s - b.frame_time_s) > dt_tol) {
    r.structural.push_back("frame times differ: " + FormatDouble(a.frame_time_s) + " s vs " + FormatDouble(b.frame_time_s) + " s");
  }
  const bool names_match = a.names == b.names && a.parents == b.parents;
  if (names_match) {
    const long long F = std::min(a.frames, b.frames);
    for (long long f = 0; f < F; ++f) {
      for (size_t j = 0; j < J; ++j) {
        ++r.keys_compared;
        bool differs = false;
        KeyDifference kd;
        const double ang = AngleDeg(a, b, f, j);
        if (ang > r.largest_rotation.deviation) r.largest_rotation = NameRotation(a, b, f, j, ang);
        if (ang > o.tol_rot_deg) {
          differs = true;
          kd = NameRotation(a, b, f, j, ang);
        }
        if (a.has_pos[j] || b.has_pos[j]) {
          const Eigen::Vector3d d = a.pos[f][j] - b.pos[f][j];
          int axis = 0;
          const double dev = d.cwiseAbs().maxCoeff(&axis);
          KeyDifference pk;
          pk.frame = f;
          pk.joint = a.names[j];
          pk.channel = r.format == "bvh" ? std::string(1, static_cast<char>('X' + axis)) + "position"
                                         : std::string("translation.") + static_cast<char>('x' + axis);
          pk.a = a.pos[f][j][axis];
          pk.b = b.pos[f][j][axis];
          pk.deviation = dev;
          if (dev > r.largest_position.deviation) r.largest_position = pk;
          if (dev > o.tol_pos && !differs) {
            differs = true;
            kd = pk;
          }
        }
        const double wdev = (a.world[f][j] - b.world[f][j]).norm();
        if (wdev > r.max_world_deviation) {
          r.max_world_deviation = wdev;
          r.largest_world = KeyDifference{f, a.names[j], "world position", 0, wdev, wdev};
        }
        if (differs) {
          if (r.keys_different == 0) r.first = kd;
          ++r.keys_different;
        }
      }
    }
  }
  r.equal = r.structural.empty() && r.keys_different == 0 && r.max_world_deviation <= o.tol_pos * 10;
  if (r.structural.empty() && r.keys_different == 0 && !r.equal) {
    r.structural.push_back("world joint positions differ by up to " + FormatDouble(r.max_world_deviation));
  }
  return r;
}

std::string DiffResult::Summary(const std::string& a, const std::string& b) const {
  if (equal) {
    return "equal: " + a + " and " + b + " (" + format + ", " + std::to_string(keys_compared) +
           " keys; largest rotation difference " + FormatFixed(largest_rotation.deviation, 6) +
           " deg, position " + FormatDouble(largest_position.deviation) + ", world " + FormatDouble(max_world_deviation) + ")\n";
  }
  std::string s = "differ: " + a + " and " + b + " (" + format + ")\n";
  constexpr size_t kShown = 8;  // Keep it to one screen.
  for (size_t i = 0; i < structural.size() && i < kShown; ++i) s += "  " + structural[i] + "\n";
  if (structural.size() > kShown) s += "  (+" + std::to_string(structural.size() - kShown) + " more structural differences; --json lists all)\n";
  if (keys_different) {
    auto key = [](const KeyDifference& k, bool rotation) {
      std::string t = "frame " + std::to_string(k.frame) + ", joint " + k.joint + ", " + k.channel;
      if (k.channel != "rotation" && k.channel != "world position") t += ": " + FormatDouble(k.a) + " vs " + FormatDouble(k.b);
      t += " (" + (rotation ? FormatFixed(k.deviation, 6) + " deg" : FormatDouble(k.deviation)) + ")";
      return t;
    };
    const bool first_rot = first.channel.find("rotation") != std::string::npos;
    s += "  " + std::to_string(keys_different) + " of " + std::to_string(keys_compared) + " keys differ\n";
    s += "  first: " + key(first, first_rot) + "\n";
    s += "  largest rotation: " + key(largest_rotation, true) + "\n";
    if (largest_position.frame >= 0) s += "  largest position: " + key(largest_position, false) + "\n";
  }
  if (largest_world.frame >= 0) {
    s += "  world joint positions (forward kinematics): up to " + FormatDouble(max_world_deviation) + " at frame " +
         std::to_string(largest_world.frame) + ", joint " + largest_world.joint + "\n";
  }
  return s;
}

std::string DiffResult::Json(const std::string& a, const std::string& b) const {
  auto key = [](const KeyDifference& k) {
    return nlohmann::ordered_json{{"frame", k.frame}, {"joint", k.joint}, {"channel", k.channel},
                                  {"a", k.a}, {"b", k.b}, {"deviation", k.deviation}};
  };
  nlohmann::ordered_json j;
  j["a"] = a;
  j["b"] = b;
  j["format"] = format;
  j["equal"] = equal;
  j["structural"] = structural;
  j["keys_compared"] = keys_compared;
  j["keys_different"] = keys_different;
  if (keys_different) j["first"] = key(first);
  j["largest_rotation"] = key(largest_rotation);
  j["largest_position"] = key(largest_position);
  j["max_world_deviation"] = max_world_deviation;
  if (largest_world.frame >= 0) j["largest_world"] = key(largest_world);
  return j.dump(2) + "\n";
}

}  // namespace gaitlift::exporters
