#pragma once
// Helpers for the cross-process DDS tests: start the network programs by PID (posix_spawn), stop
// them by PID, temporary directories, the server's JSON status over HTTP. Each test takes its DDS
// domain from a DomainLease (proto/tests/domain_lease.hpp) declared before its processes.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

// Include Eigen-using headers before this one: <resolv.h> (via httplib) defines a macro _res.
#include <httplib.h>
#include <nlohmann/json.hpp>

#include "proto/tests/domain_lease.hpp"

extern char** environ;

namespace ldrn::testing {

inline std::string bin_dir() {
  const char* b = std::getenv("LDRN_BIN_DIR");
  return b ? b : "build/bin";
}
inline std::string data_dir() { return "tests/data/matrtklib_static"; }

class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    path_ = (std::filesystem::temp_directory_path() / ("ldrn_dds_" + tag + "_" + std::to_string(::getpid()))).string();
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    if (!std::getenv("LDRN_KEEP_TMP")) std::filesystem::remove_all(path_);
  }
  std::string operator/(const std::string& f) const { return path_ + "/" + f; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }
inline std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A child process started with the test's environment (CYCLONEDDS_URI from ctest), stdout and
// stderr to a log file. Destruction kills it (SIGKILL) if still running.
class Proc {
 public:
  Proc(const std::vector<std::string>& argv, const std::string& log) : log_(log) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Proc() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      wait();
    }
  }
  Proc(const Proc&) = delete;
  Proc& operator=(const Proc&) = delete;
  pid_t pid() const { return pid_; }
  bool running() {
    if (pid_ <= 0 || status_) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
      status_ = st;
      return false;
    }
    return true;
  }
  void signal(int sig) {
    if (running()) ::kill(pid_, sig);
  }
  // Exit code (128 + signal when killed); waits at most timeout, then SIGKILLs.
  int wait(std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (running()) {
      ::kill(pid_, SIGKILL);
      int st = 0;
      ::waitpid(pid_, &st, 0);
      status_ = st;
    }
    if (!status_) return -1;
    return WIFEXITED(*status_) ? WEXITSTATUS(*status_) : 128 + WTERMSIG(*status_);
  }
  std::string log() const { return read_file(log_); }

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
  std::string log_;
};

inline bool wait_for(const std::function<bool()>& cond, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return cond();
}

// Server started with an ephemeral HTTP port; port() waits for its port file.
struct Server {
  Server(const TempDir& d, uint32_t domain, const std::string& archive, const std::vector<std::string>& extra = {},
         const std::string& log_name = "server.log")
      : port_file(d / (log_name + ".port")) {
    std::filesystem::remove(port_file);
    std::vector<std::string> argv = {bin_dir() + "/ldrn_server", "--domain", std::to_string(domain), "--archive",
                                     archive, "--http-port", "0", "--port-file", port_file};
    argv.insert(argv.end(), extra.begin(), extra.end());
    proc = std::make_unique<Proc>(argv, d / log_name);
  }
  int port() {
    wait_for([&] { return std::filesystem::exists(port_file) && !read_file(port_file).empty(); }, std::chrono::seconds(10));
    return std::atoi(read_file(port_file).c_str());
  }
  std::optional<nlohmann::json> status() {
    httplib::Client c("127.0.0.1", port());
    auto r = c.Get("/api/status");
    if (!r || r->status != 200) return std::nullopt;
    auto j = nlohmann::json::parse(r->body, nullptr, false);
    if (j.is_discarded()) return std::nullopt;
    return j;
  }
  std::string port_file;
  std::unique_ptr<Proc> proc;
};

inline std::string station_toml(const std::string& id, uint32_t domain, int wait_subscribers = 1,
                                const std::string& extra = "") {
  return "[station]\nid = \"" + id + "\"\n" + extra + "[dds]\ndomain_id = " + std::to_string(domain) +
         "\n[publish]\nwait_subscribers = " + std::to_string(wait_subscribers) + "\n";
}

inline std::vector<std::string> station_argv(const std::string& cfg, double speed, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a = {bin_dir() + "/ldrn_station", "--config", cfg, "--rinex", data_dir() + "/base.obs",
                                "--nav", data_dir() + "/base.nav", "--speed", std::to_string(speed), "--quiet"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

inline std::vector<std::string> rover_argv(const std::string& out, uint32_t domain, double speed,
                                           const std::vector<std::string>& extra = {}) {
  const std::string cfg = out + ".toml";
  write_file(cfg, "[live]\nbase_wait_ms = 200\n");
  std::vector<std::string> a = {bin_dir() + "/ldrn_rover_live", "--config", cfg, "--rinex", data_dir() + "/rover.obs", "--nav",
                                data_dir() + "/base.nav", "--speed", std::to_string(speed), "--out", out, "--domain",
                                std::to_string(domain)};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Rows of a CSV file (header skipped), split on commas.
inline std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  while (std::getline(f, line)) {
    std::vector<std::string> r;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) r.push_back(c);
    if (!line.empty() && line.back() == ',') r.push_back("");
    rows.push_back(r);
  }
  return rows;
}

}  // namespace ldrn::testing
