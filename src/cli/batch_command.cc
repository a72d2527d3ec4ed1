// gaitlift batch: one `convert` per row of a manifest, in parallel child
// processes, resumable, with a JSON report of every row.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "command_registry.h"
#include "gaitlift/core/atomic_file.h"
#include "gaitlift/core/text.h"
#include "solve_options.h"

namespace gaitlift::cli {
namespace fs = std::filesystem;
namespace {

// Columns that name files: relative to the manifest's folder.
const std::set<std::string> kPathColumns = {"tracks", "camera", "skeleton"};
// Option columns that are flags (a true cell adds the flag).
const std::set<std::string> kFlagColumns = {"normalise", "normalize", "keep-swaps", "force", "arm-swing", "no-mesh",
                                            "keep-offscreen"};

struct Row {
  size_t number = 0;  // 1-based data row.
  std::string tracks;
  std::vector<std::string> outputs;  // Under the output folder.
  std::vector<std::string> args;     // The convert command line, without the program name.
};

struct Manifest {
  std::string path;
  std::vector<Row> rows;
};

std::string Unquote(std::string_view cell) {
  std::string_view s = Trim(cell);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return std::string(s);
}

bool IsTrue(const std::string& v) {
  const std::string l = ToLower(v);
  return l == "1" || l == "true" || l == "yes" || l == "on";
}

StatusOr<Manifest> ReadManifest(const std::string& path, const std::string& out_dir, int threads) {
  GAITLIFT_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  if (HasUtf8Bom(text)) text = text.substr(3);
  const std::vector<std::string_view> lines = SplitLines(text);
  if (lines.empty() || Trim(lines[0]).empty()) {
    return InvalidArgument(path + ": line 1: expected a header naming the columns tracks,camera,output");
  }
  std::vector<std::string> header;
  for (std::string_view c : SplitFields(lines[0], ',')) {
    std::string name = ToLower(Unquote(c));
    for (char& ch : name) {
      if (ch == '_') ch = '-';
    }
    header.push_back(name);
  }
  auto column = [&](const std::string& name) {
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  };
  for (const char* required : {"tracks", "camera", "output"}) {
    if (column(required) < 0) {
      return InvalidArgument(path + ": line 1: no '" + std::string(required) +
                             "' column; the header needs tracks,camera,output (then any convert option, e.g. thigh,shank)");
    }
  }
  for (size_t i = 0; i < header.size(); ++i) {
    for (size_t k = i + 1; k < header.size(); ++k) {
      if (header[i] == header[k]) return InvalidArgument(path + ": line 1: column '" + header[i] + "' named twice");
    }
  }
  const fs::path base = fs::path(path).parent_path();
  Manifest m;
  m.path = path;
  for (size_t l = 1; l < lines.size(); ++l) {
    if (Trim(lines[l]).empty()) continue;
    const std::vector<std::string_view> cells = SplitFields(lines[l], ',');
    if (cells.size() != header.size()) {
      return InvalidArgument(path + ": line " + std::to_string(l + 1) + ": has " + std::to_string(cells.size()) +
                             " cells, the header " + std::to_string(header.size()));
    }
    Row row;
    row.number = m.rows.size() + 1;
    std::vector<std::string> options;
    std::string camera;
    for (size_t c = 0; c < header.size(); ++c) {
      std::string v = Unquote(cells[c]);
      const std::string& name = header[c];
      if (v.empty()) continue;  // The default.
      if (kPathColumns.count(name) && !fs::path(v).is_absolute()) v = (base / v).lexically_normal().string();
      if (name == "tracks") {
        row.tracks = v;
      } else if (name == "camera") {
        camera = v;
      } else if (name == "output") {
        for (std::string_view o : SplitFields(v, ';')) {
          const std::string one(Trim(o));
          if (fs::path(one).is_absolute() || one.find("..") != std::string::npos) {
            return InvalidArgument(path + ": line " + std::to_string(l + 1) + ", column output: '" + one +
                                   "' must be a name under the output folder (no absolute path, no ..)");
          }
          if (!one.empty()) row.outputs.push_back((fs::path(out_dir) / one).string());
        }
      } else if (kFlagColumns.count(name)) {
        if (IsTrue(v)) options.push_back("--" + name);
      } else {
        options.push_back("--" + name);
        options.push_back(v);
      }
    }
    if (row.tracks.empty() || camera.empty() || row.outputs.empty()) {
      return InvalidArgument(path + ": line " + std::to_string(l + 1) + ": tracks, camera and output must not be empty");
    }
    row.args = {"convert", row.tracks, "--camera", camera, "--threads", std::to_string(threads), "-q"};
    for (const std::string& o : row.outputs) {
      row.args.push_back("-o");
      row.args.push_back(o);
    }
    row.args.insert(row.args.end(), options.begin(), options.end());
    m.rows.push_back(std::move(row));
  }
  if (m.rows.empty()) return InvalidArgument(path + ": no rows after the header");
  return m;
}

struct Result {
  std::string status = "pending";  // ok, failed, skipped.
  int exit_code = 0;
  std::string message;
  double seconds = 0;
};

bool Complete(const Row& row) {
  for (const std::string& o : row.outputs) {
    std::error_code ec;
    if (!fs::is_regular_file(o, ec)) return false;
  }
  return true;
}

struct Child {
  pid_t pid = -1;
  size_t row = 0;
  std::string log;
  std::chrono::steady_clock::time_point start;
};

std::string SelfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("gaitlift") : p.string();
}

StatusOr<Child> Start(const Row& row, const std::string& exe, const std::string& log) {
  Child c;
  c.row = row.number;
  c.log = log;
  c.start = std::chrono::steady_clock::now();
  std::vector<std::string> argv_s = {exe};
  argv_s.insert(argv_s.end(), row.args.begin(), row.args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return IoError("batch: cannot start a process for row " + std::to_string(row.number));
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 2);
      dup2(fd, 1);
      close(fd);
    }
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  c.pid = pid;
  return c;
}

// The child's one error line (or its last line) as the row's message.
std::string Message(const std::string& log) {
  std::ifstream in(log);
  std::string line, last, error;
  while (std::getline(in, line)) {
    if (line.rfind("error: ", 0) == 0) error = line.substr(7);
    if (!Trim(line).empty()) last = line;
  }
  return error.empty() ? last : error;
}

nlohmann::ordered_json RowJson(const Row& row, const Result& r) {
  nlohmann::ordered_json j;
  j["row"] = row.number;
  j["tracks"] = row.tracks;
  j["outputs"] = row.outputs;
  j["status"] = r.status;
  j["exit_code"] = r.exit_code;
  j["message"] = r.message;
  j["seconds"] = r.seconds;
  return j;
}

}  // namespace

Command AddBatchCommand(CLI::App& app) {
  struct Args {
    std::string manifest, out_dir;
    int jobs = 0;
    size_t row = 0;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "batch",
      "Convert every row of a manifest CSV, in parallel. Columns: tracks,camera,output, then any convert\n"
      "option as a column (thigh, shank, height, fps, format, skeleton, bvh-units, ...; a flag column is true\n"
      "with 1/true/yes; an empty cell is the default). Paths are relative to the manifest's folder; outputs\n"
      "(several separated by ';') relative to DIR, the extension picking the format. Every good row is converted\n"
      "even when others fail; DIR/batch_report.json says how each went. Rows whose outputs exist are skipped\n"
      "(outputs are written atomically, so an existing one is complete): re-running resumes.\n"
      "Exit code 0 when every row converted or was skipped, 1 when any failed, 2 for a bad manifest.\n"
      "Example: gaitlift batch clips.csv -o out/ --jobs 2\n"
      "Slurm: #SBATCH --array=1-N, then gaitlift batch clips.csv -o out/ --row $SLURM_ARRAY_TASK_ID");
  sub->add_option("manifest", args->manifest, "Manifest CSV (tracks,camera,output[,option columns])")->required();
  sub->add_option("-o,--output-dir", args->out_dir, "Folder for the outputs and batch_report.json")->required();
  sub->add_option("--jobs", args->jobs, "Rows converted at once (default: one per core)")->capture_default_str();
  sub->add_option("--row", args->row,
                  "Convert only this row (1 = the first after the header), e.g. a Slurm array task; its report goes\n"
                  "to DIR/batch_report.row-K.json");
  sub->add_flag("-q,--quiet", args->quiet, "Print nothing but failures");
  return {sub, [args](std::ostream& out, std::ostream& err) -> StatusOr<int> {
            const int cores = CoreCount();
            const int jobs = args->jobs > 0 ? args->jobs : cores;
            if (args->jobs < 0) return InvalidArgument("--jobs: must be >= 0 (0: one per core)");
            std::error_code ec;
            fs::create_directories(args->out_dir, ec);
            if (!fs::is_directory(args->out_dir, ec)) {
              return IoError("-o " + args->out_dir + ": cannot create the output folder");
            }
            const int threads = std::max(1, cores / std::max(1, jobs));
            GAITLIFT_ASSIGN_OR_RETURN(Manifest m, ReadManifest(args->manifest, args->out_dir, threads));
            std::vector<size_t> todo;
            if (args->row > 0) {
              if (args->row > m.rows.size()) {
                return InvalidArgument("--row " + std::to_string(args->row) + ": " + args->manifest + " has " +
                                       std::to_string(m.rows.size()) + " rows (1 to " + std::to_string(m.rows.size()) + ")");
              }
              todo.push_back(args->row - 1);
            } else {
              for (size_t i = 0; i < m.rows.size(); ++i) todo.push_back(i);
            }
            std::vector<Result> results(m.rows.size());
            const std::string exe = SelfExe();
            const fs::path logs = fs::path(args->out_dir) / ".batch_logs";
            fs::create_directories(logs, ec);
            const bool tty = !args->quiet && isatty(2);
            size_t done = 0, failed = 0, skipped = 0;
            auto progress = [&] {
              if (tty) err << "\rbatch: " << done << "/" << todo.size() << " rows (" << failed << " failed, " << skipped
                           << " skipped)" << std::flush;
            };
            std::map<pid_t, Child> running;
            size_t next = 0;
            while (next < todo.size() || !running.empty()) {
              while (next < todo.size() && static_cast<int>(running.size()) < jobs) {
                const Row& row = m.rows[todo[next++]];
                Result& r = results[row.number - 1];
                if (Complete(row)) {
                  r.status = "skipped";
                  ++skipped;
                  ++done;
                  progress();
                  continue;
                }
                for (const std::string& o : row.outputs) fs::create_directories(fs::path(o).parent_path(), ec);
                GAITLIFT_ASSIGN_OR_RETURN(Child c,
                                          Start(row, exe, (logs / ("row-" + std::to_string(row.number) + ".log")).string()));
                running[c.pid] = c;
              }
              if (running.empty()) break;
              int status = 0;
              const pid_t pid = waitpid(-1, &status, 0);
              if (pid < 0) break;
              const auto it = running.find(pid);
              if (it == running.end()) continue;
              const Child c = it->second;
              running.erase(it);
              Result& r = results[c.row - 1];
              r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c.start).count();
              r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
              r.status = r.exit_code == 0 ? "ok" : "failed";
              r.message = r.exit_code == 0 ? "" : Message(c.log);
              if (r.exit_code != 0) {
                ++failed;
                if (tty) err << "\n";
                err << "error: " << args->manifest << ": row " << c.row << " (" << m.rows[c.row - 1].tracks
                    << "): exit " << r.exit_code << ": " << r.message << "\n";
              }
              fs::remove(c.log, ec);
              ++done;
              progress();
            }
            if (tty) err << "\n";
            fs::remove(logs, ec);  // Only when empty.
            nlohmann::ordered_json report;
            report["manifest"] = args->manifest;
            report["output_dir"] = args->out_dir;
            nlohmann::ordered_json rows = nlohmann::ordered_json::array();
            size_t ok = 0;
            for (size_t i : todo) {
              rows.push_back(RowJson(m.rows[i], results[i]));
              ok += results[i].status == "ok";
            }
            report["rows"] = rows;
            report["summary"] = {{"rows", todo.size()}, {"ok", ok}, {"failed", failed}, {"skipped", skipped}};
            const std::string name =
                args->row > 0 ? "batch_report.row-" + std::to_string(args->row) + ".json" : "batch_report.json";
            GAITLIFT_RETURN_IF_ERROR(WriteFileAtomically((fs::path(args->out_dir) / name).string(), report.dump(2) + "\n"));
            if (!args->quiet) {
              out << "batch: " << ok << " converted, " << skipped << " skipped, " << failed << " failed of "
                  << todo.size() << " rows; report in " << (fs::path(args->out_dir) / name).string() << "\n";
            }
            if (args->row > 0) return results[args->row - 1].exit_code;
            return failed > 0 ? 1 : 0;
          }};
}

}  // namespace gaitlift::cli
