#include <cmath>
#include <set>

#include "gaitlift/core/text.h"
#include "gaitlift/io/bvh_document.h"

namespace gaitlift::io::bvh {

const char* ChannelName(Channel c) {
  static const char* kNames[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
  return kNames[static_cast<int>(c)];
}

int Document::Find(const std::string& n) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == n) return static_cast<int>(i);
  }
  return -1;
}

std::vector<int> Document::Children(int j) const {
  std::vector<int> c;
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].parent == j) c.push_back(static_cast<int>(i));
  }
  return c;
}

Status Document::Validate() const {
  if (joints.empty()) return InvalidArgument("no joints");
  std::set<std::string> names;
  int channels = 0;
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].parent >= static_cast<int>(i))
      return InvalidArgument("joint " + joints[i].name + ": parent after child");
    if (!names.insert(joints[i].name).second) return InvalidArgument("joint name '" + joints[i].name + "' used twice");
    if (joints[i].first_channel != channels) return Internal("channel layout inconsistent");
    channels += static_cast<int>(joints[i].channels.size());
  }
  if (channels != num_channels) return Internal("channel count inconsistent");
  if (num_frames < 1) return InvalidArgument("Frames: must be at least 1");
  if (!(frame_time_s > 0.0) || !std::isfinite(frame_time_s)) return InvalidArgument("Frame Time: must be > 0");
  if (motion.size() != static_cast<size_t>(num_frames) * static_cast<size_t>(num_channels)) {
    return InvalidArgument("motion has the wrong number of values");
  }
  for (double v : motion) {
    if (!std::isfinite(v)) return InvalidArgument("motion has a non-finite value");
  }
  return Status::Ok();
}

namespace {

struct Token {
  std::string_view text;
  size_t line;  // 1-based.
};

class Parser {
 public:
  Parser(const std::string& text, std::string name) : name_(std::move(name)) { lines_ = SplitLines(text); }

  StatusOr<Document> Parse() {
    // Tokenise the hierarchy up to MOTION.
    size_t motion_line = lines_.size();
    for (size_t i = 0; i < lines_.size() && motion_line == lines_.size(); ++i) {
      for (std::string_view tok : SplitWhitespace(lines_[i])) {
        // Braces glued to words ("ROOT Hips{") are split off.
        while (!tok.empty()) {
          const size_t b = tok.find_first_of("{}");
          if (b == std::string_view::npos) {
            tokens_.push_back({tok, i + 1});
            break;
          }
          if (b > 0) tokens_.push_back({tok.substr(0, b), i + 1});
          tokens_.push_back({tok.substr(b, 1), i + 1});
          tok.remove_prefix(b + 1);
        }
        if (!tokens_.empty() && IEquals(tokens_.back().text, "MOTION")) {
          tokens_.pop_back();
          motion_line = i;
          break;
        }
      }
    }
    if (tokens_.empty() || !IEquals(tokens_[0].text, "HIERARCHY")) {
      return Err(tokens_.empty() ? 1 : tokens_[0].line, "expected the keyword HIERARCHY at the start of the file");
    }
    pos_ = 1;
    while (pos_ < tokens_.size()) {
      if (IEquals(tokens_[pos_].text, "Frames:") || IEquals(tokens_[pos_].text, "Frames")) {
        return Err(tokens_[pos_].line, "expected MOTION before 'Frames:'");
      }
      if (!IEquals(tokens_[pos_].text, "ROOT")) {
        return Err(tokens_[pos_].line, "expected ROOT, found '" + std::string(tokens_[pos_].text) + "'");
      }
      ++pos_;
      GAITLIFT_RETURN_IF_ERROR(ParseJoint(-1, 1));
    }
    if (doc_.joints.empty()) return Err(lines_.size(), "no ROOT joint in the HIERARCHY");
    if (motion_line == lines_.size())
      return Err(lines_.size(), "no MOTION section; expected MOTION, Frames: N, Frame Time: dt");
    GAITLIFT_RETURN_IF_ERROR(ParseMotion(motion_line));
    GAITLIFT_RETURN_IF_ERROR(doc_.Validate().WithPrefix(name_));
    return std::move(doc_);
  }

 private:
  Status Err(size_t line, const std::string& what) const {
    return InvalidArgument(name_ + ": line " + std::to_string(line) + ": " + what);
  }

  size_t LastLine() const { return tokens_.empty() ? 1 : tokens_.back().line; }

  StatusOr<Token> Next(const char* expected) {
    if (pos_ >= tokens_.size())
      return Err(LastLine(), std::string("unexpected end of HIERARCHY; expected ") + expected);
    return tokens_[pos_++];
  }

  Status Expect(const char* word) {
    GAITLIFT_ASSIGN_OR_RETURN(Token t, Next(word));
    if (!IEquals(t.text, word))
      return Err(t.line, std::string("expected '") + word + "', found '" + std::string(t.text) + "'");
    return Status::Ok();
  }

  StatusOr<Eigen::Vector3d> ParseOffset() {
    GAITLIFT_RETURN_IF_ERROR(Expect("OFFSET"));
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) {
      GAITLIFT_ASSIGN_OR_RETURN(Token t, Next("an OFFSET value"));
      const std::optional<double> d = ParseDouble(t.text);
      if (!d || !std::isfinite(*d)) {
        return Err(t.line, "OFFSET value '" + std::string(t.text) + "' is not a finite number (use '.' decimals)");
      }
      v[k] = *d;
    }
    return v;
  }

  Status ParseJoint(int parent, int depth) {
    if (depth > kMaxDepth)
      return Err(tokens_[pos_ - 1].line, "hierarchy nested deeper than " + std::to_string(kMaxDepth));
    if (static_cast<int>(doc_.joints.size()) >= kMaxJoints) {
      return Err(tokens_[pos_ - 1].line, "more than " + std::to_string(kMaxJoints) + " joints");
    }
    GAITLIFT_ASSIGN_OR_RETURN(Token name, Next("a joint name"));
    if (name.text == "{" || name.text == "}") return Err(name.line, "expected a joint name before '{'");
    Joint joint;
    joint.name = std::string(name.text);
    for (const Joint& j : doc_.joints) {
      if (j.name == joint.name)
        return Err(name.line, "joint name '" + joint.name + "' is used twice; names must be unique");
    }
    joint.parent = parent;
    GAITLIFT_RETURN_IF_ERROR(Expect("{"));
    GAITLIFT_ASSIGN_OR_RETURN(joint.offset, ParseOffset());
    GAITLIFT_ASSIGN_OR_RETURN(Token ch, Next("CHANNELS"));
    if (!IEquals(ch.text, "CHANNELS"))
      return Err(ch.line, "expected CHANNELS after OFFSET, found '" + std::string(ch.text) + "'");
    GAITLIFT_ASSIGN_OR_RETURN(Token count, Next("a channel count"));
    const std::optional<long long> n = ParseInt(count.text);
    if (!n || *n < 0 || *n > 6)
      return Err(count.line, "CHANNELS count '" + std::string(count.text) + "' must be 0 to 6");
    std::set<Channel> seen;
    for (long long k = 0; k < *n; ++k) {
      GAITLIFT_ASSIGN_OR_RETURN(Token c, Next("a channel name"));
      std::optional<Channel> channel;
      for (int i = 0; i < 6; ++i) {
        if (IEquals(c.text, ChannelName(static_cast<Channel>(i)))) channel = static_cast<Channel>(i);
      }
      if (!channel)
        return Err(c.line, "unknown channel '" + std::string(c.text) + "'; expected Xposition ... Zrotation");
      if (!seen.insert(*channel).second) return Err(c.line, "channel " + std::string(c.text) + " given twice");
      joint.channels.push_back(*channel);
    }
    joint.first_channel = doc_.num_channels;
    doc_.num_channels += static_cast<int>(joint.channels.size());
    const int index = static_cast<int>(doc_.joints.size());
    doc_.joints.push_back(joint);
    while (true) {
      GAITLIFT_ASSIGN_OR_RETURN(Token t, Next("JOINT, End Site or '}'"));
      if (t.text == "}") return Status::Ok();
      if (IEquals(t.text, "JOINT")) {
        GAITLIFT_RETURN_IF_ERROR(ParseJoint(index, depth + 1));
      } else if (IEquals(t.text, "End")) {
        GAITLIFT_RETURN_IF_ERROR(Expect("Site"));
        GAITLIFT_RETURN_IF_ERROR(Expect("{"));
        GAITLIFT_ASSIGN_OR_RETURN(Eigen::Vector3d end, ParseOffset());
        GAITLIFT_RETURN_IF_ERROR(Expect("}"));
        doc_.joints[index].end_site = end;
      } else {
        return Err(t.line, "expected JOINT, End Site or '}', found '" + std::string(t.text) + "'");
      }
    }
  }

  // Reads "Key: value" where the key may be one or two words and the colon
  // may be glued or spaced; returns the value text.
  StatusOr<std::string_view> KeyValue(size_t* li, std::string_view key) {
    while (*li < lines_.size() && Trim(lines_[*li]).empty()) ++*li;
    if (*li >= lines_.size()) return Err(lines_.size(), "missing '" + std::string(key) + "' line");
    std::string_view line = Trim(lines_[*li]);
    const size_t colon = line.find(':');
    if (colon == std::string_view::npos) return Err(*li + 1, "expected '" + std::string(key) + " value'");
    std::string k;
    for (std::string_view w : SplitWhitespace(line.substr(0, colon))) k += (k.empty() ? "" : " ") + std::string(w);
    if (!IEquals(k, key))
      return Err(*li + 1, "expected '" + std::string(key) + ":', found '" + std::string(line.substr(0, colon)) + ":'");
    const std::string_view v = Trim(line.substr(colon + 1));
    ++*li;
    return v;
  }

  Status ParseMotion(size_t motion_line) {
    // The MOTION keyword's line may carry nothing else.
    size_t li = motion_line + 1;
    GAITLIFT_ASSIGN_OR_RETURN(std::string_view frames_text, KeyValue(&li, "Frames"));
    const std::optional<long long> frames = ParseInt(frames_text);
    if (!frames || *frames < 1) {
      return Err(li, "Frames: '" + std::string(frames_text) + "' must be a whole number >= 1");
    }
    if (*frames > kMaxFrames)
      return Err(li, "Frames: " + std::to_string(*frames) + " is more than the limit of " + std::to_string(kMaxFrames));
    GAITLIFT_ASSIGN_OR_RETURN(std::string_view dt_text, KeyValue(&li, "Frame Time"));
    const std::optional<double> dt = ParseDouble(dt_text);
    if (!dt || !std::isfinite(*dt) || *dt <= 0) {
      return Err(li, "Frame Time: '" + std::string(dt_text) + "' must be a number of seconds > 0 (use '.' decimals)");
    }
    // Count the rows before allocating.
    long long rows = 0;
    for (size_t i = li; i < lines_.size(); ++i) rows += Trim(lines_[i]).empty() ? 0 : 1;
    if (rows < *frames) {
      return Err(lines_.size(), "Frames: says " + std::to_string(*frames) + " but only " + std::to_string(rows) +
                                    " frame rows follow");
    }
    if (rows > *frames) {
      return Err(lines_.size(),
                 std::to_string(rows) + " frame rows follow but Frames: says " + std::to_string(*frames));
    }
    doc_.num_frames = *frames;
    doc_.frame_time_s = *dt;
    doc_.motion.reserve(static_cast<size_t>(*frames) * doc_.num_channels);
    for (size_t i = li; i < lines_.size(); ++i) {
      if (Trim(lines_[i]).empty()) continue;
      const std::vector<std::string_view> vals = SplitWhitespace(lines_[i]);
      if (static_cast<int>(vals.size()) != doc_.num_channels) {
        return Err(i + 1, "frame row has " + std::to_string(vals.size()) + " values, expected " +
                              std::to_string(doc_.num_channels) + " (one per channel)");
      }
      for (size_t k = 0; k < vals.size(); ++k) {
        const std::optional<double> v = ParseDouble(vals[k]);
        if (!v || !std::isfinite(*v)) {
          return Err(i + 1, "value " + std::to_string(k + 1) + " '" + std::string(vals[k]) +
                                "' is not a finite number (use '.' decimals)");
        }
        doc_.motion.push_back(*v);
      }
    }
    return Status::Ok();
  }

  std::string name_;
  std::vector<std::string_view> lines_;
  std::vector<Token> tokens_;
  size_t pos_ = 0;
  Document doc_;
};

}  // namespace

StatusOr<Document> ParseBvh(const std::string& text, const std::string& name) {
  if (HasUtf8Bom(text)) {
    return InvalidArgument(name +
                           ": line 1: starts with a UTF-8 byte-order mark, which Blender and assimp reject; "
                           "save the file without BOM");
  }
  return Parser(text, name).Parse();
}

StatusOr<Document> ReadBvh(const std::string& path) {
  GAITLIFT_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path, 1ull << 30));
  return ParseBvh(text, path);
}

}  // namespace gaitlift::io::bvh
