#include "ldrn_server/ntrip/load.hpp"

#include <fmt/format.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <asio.hpp>
#include <atomic>
#include <chrono>
#include <fstream>
#include <memory>
#include <thread>

#include "common/rtcm/frame.hpp"
#include "ldrn_server/ntrip/caster.hpp"
#include "ldrn_server/ntrip/protocol.hpp"

namespace ldrn::server::ntrip {

namespace {

using asio::ip::tcp;
using Clock = std::chrono::steady_clock;  // CLOCK_MONOTONIC: system-wide on Linux
constexpr uint16_t kLoadMessage = 4095;   // proprietary (RTCM 10403.3: 4001-4095)
constexpr const char* kMount = "LOAD";

int64_t now_ns() { return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count(); }

double cpu_s(int who) {
  rusage u{};
  getrusage(who, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// A "VmRSS:" / "VmHWM:" line of /proc/self/status, in KiB.
int64_t proc_status_kib(const std::string& key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind(key, 0) == 0) return std::stoll(line.substr(key.size()));
  return 0;
}

bool write_all(int fd, const void* p, std::size_t n) {
  const auto* b = static_cast<const char*>(p);
  while (n > 0) {
    const ssize_t k = ::write(fd, b, n);
    if (k <= 0) return false;
    b += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

// Reads exactly n bytes within timeout_s; false on timeout or EOF.
bool read_all(int fd, void* p, std::size_t n, double timeout_s) {
  auto* b = static_cast<char*>(p);
  const auto end = Clock::now() + std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000));
  while (n > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()).count();
    if (left <= 0) return false;
    pollfd pf{fd, POLLIN, 0};
    if (::poll(&pf, 1, static_cast<int>(left)) <= 0) continue;
    const ssize_t k = ::read(fd, b, n);
    if (k <= 0) return false;
    b += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

std::vector<uint8_t> load_frame(uint32_t seq, int64_t stamp_ns, int payload_bytes) {
  std::vector<uint8_t> p(static_cast<std::size_t>(payload_bytes));
  p[0] = static_cast<uint8_t>(kLoadMessage >> 4);
  p[1] = static_cast<uint8_t>((kLoadMessage & 0xF) << 4);
  for (int i = 0; i < 4; ++i) p[2 + static_cast<std::size_t>(i)] = static_cast<uint8_t>(seq >> (24 - 8 * i));
  const auto st = static_cast<uint64_t>(stamp_ns);
  for (int i = 0; i < 8; ++i) p[6 + static_cast<std::size_t>(i)] = static_cast<uint8_t>(st >> (56 - 8 * i));
  for (std::size_t i = 14; i < p.size(); ++i) p[i] = static_cast<uint8_t>(seq + i);
  return *rtcm::encode_frame(p);
}

// ---- The caster process (child of fork). Protocol on the pipes: child -> parent: int32 port;
// parent -> child: 'g' (clients connected); child -> parent: CasterProcessReport;
// parent -> child: 'q'.
[[noreturn]] void caster_child(const LoadOptions& o, int to_parent, int from_parent) {
  CasterOptions co;
  co.port = 0;
  co.client_queue_max_bytes = o.client_queue_max_bytes;
  co.socket_send_buffer_bytes = o.socket_send_buffer_bytes;
  co.max_clients = co.max_clients_per_address = static_cast<std::size_t>(o.clients) + 16;
  Caster caster(co, [](UploadEvent&&) { return gnss::Status{gnss::Error{"load", "no uploads"}}; },
                [] { return gnss::GpsTime::from_week_tow(2320, 0); });
  auto port = caster.start();
  const int32_t p = port ? *port : -1;
  MountInfo m;
  m.name = kMount;
  m.str.identifier = "load";
  caster.set_mount(m);
  CasterProcessReport r;
  r.rss_baseline_kib = proc_status_kib("VmRSS:");
  write_all(to_parent, &p, sizeof p);
  char go = 0;
  if (p < 0 || !read_all(from_parent, &go, 1, 3600) || go != 'g') _exit(2);
  r.rss_idle_clients_kib = proc_status_kib("VmRSS:");
  const double cpu0 = cpu_s(RUSAGE_SELF);
  const auto t0 = Clock::now();
  const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / o.frame_rate_hz));
  const auto end = t0 + std::chrono::nanoseconds(static_cast<int64_t>(o.duration_s * 1e9));
  uint32_t seq = 0;
  for (;; ++seq) {
    const auto due = t0 + period * seq;
    if (due >= end) break;
    std::this_thread::sleep_until(due);
    auto f = load_frame(seq, now_ns(), o.frame_payload_bytes);
    const auto c0 = Clock::now();
    caster.publish(kMount, std::move(f));
    r.max_publish_call_us = std::max(r.max_publish_call_us, std::chrono::duration<double, std::micro>(Clock::now() - c0).count());
  }
  // The fan-out of the last frames runs on the caster thread: wait for it (bounded).
  const auto wait_end = Clock::now() + std::chrono::seconds(10);
  while (caster.stats().frames_published < seq && Clock::now() < wait_end) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  r.publish_window_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.cpu_s = cpu_s(RUSAGE_SELF) - cpu0;
  r.frames_published = seq;
  r.rss_end_kib = proc_status_kib("VmRSS:");
  r.hwm_kib = proc_status_kib("VmHWM:");
  r.evicted_slow = caster.stats().evicted_slow;
  r.bytes_sent = caster.stats().bytes_sent;
  r.clients_at_end = caster.stats().clients_now;
  write_all(to_parent, &r, sizeof r);
  char q = 0;
  read_all(from_parent, &q, 1, 3600);
  caster.stop();
  _exit(0);
}

struct Child {
  pid_t pid = -1;
  int to_child = -1, from_child = -1;
  int port = 0;
};

gnss::Result<Child> spawn_caster(const LoadOptions& o) {
  int up[2], down[2];
  if (::pipe(up) != 0 || ::pipe(down) != 0) return gnss::Error{"ntrip load", "pipe failed"};
  const pid_t pid = ::fork();
  if (pid < 0) return gnss::Error{"ntrip load", "fork failed"};
  if (pid == 0) {
    ::close(up[0]);
    ::close(down[1]);
    caster_child(o, up[1], down[0]);
  }
  ::close(up[1]);
  ::close(down[0]);
  Child c{pid, down[1], up[0], 0};
  int32_t port = -1;
  if (!read_all(c.from_child, &port, sizeof port, 20) || port <= 0)
    return gnss::Error{"ntrip load", "the caster process did not start"};
  c.port = port;
  return c;
}

void finish_child(Child& c) {
  const char q = 'q';
  write_all(c.to_child, &q, 1);
  int st = 0;
  ::waitpid(c.pid, &st, 0);
  ::close(c.to_child);
  ::close(c.from_child);
}

// ---- The clients of one run, on their own thread.
class ClientSet {
 public:
  ClientSet(int port, int n, bool with_slow, const LoadOptions& o) : o_(o), frame_bytes_(static_cast<uint64_t>(o.frame_payload_bytes) + 6) {
    const auto ep = tcp::endpoint(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port));
    for (int i = 0; i < n + (with_slow ? 1 : 0); ++i) {
      auto c = std::make_unique<Conn>(io_);
      c->slow = i == n;
      c->v2 = !c->slow && i % 2 == 1;
      c->sock.open(tcp::v4());
      if (c->slow) c->sock.set_option(asio::socket_base::receive_buffer_size(o.slow_client_receive_buffer_bytes));
      c->sock.connect(ep);
      const std::string req = c->v2 ? fmt::format("GET /{} HTTP/1.1\r\nHost: 127.0.0.1\r\nNtrip-Version: Ntrip/2.0\r\nUser-Agent: NTRIP ldrn-load\r\n\r\n", kMount)
                                    : fmt::format("GET /{} HTTP/1.0\r\nUser-Agent: NTRIP ldrn-load\r\n\r\n", kMount);
      asio::write(c->sock, asio::buffer(req));
      conns_.push_back(std::move(c));
    }
    for (auto& c : conns_) read(*c);
    work_.emplace(asio::make_work_guard(io_));
    thread_ = std::thread([this] {
      io_.run();
      thread_cpu_s_ = cpu_s(RUSAGE_THREAD);
    });
  }
  ~ClientSet() { stop(); }

  int heads() const { return heads_; }
  int failed() const { return failed_; }
  int complete() const { return complete_; }
  bool slow_closed() const { return slow_closed_; }
  void expect(uint64_t frames) {
    asio::post(io_, [this, frames] {
      expected_ = frames;
      for (auto& c : conns_) check_complete(*c);
    });
  }
  // The slow client reads again (everything left, to the close).
  void drain_slow() {
    asio::post(io_, [this] {
      for (auto& c : conns_)
        if (c->slow) c->draining = true, read(*c);
    });
  }
  void stop() {
    if (!thread_.joinable()) return;
    work_.reset();
    asio::post(io_, [this] {
      for (auto& c : conns_) {
        asio::error_code ec;
        c->sock.close(ec);
      }
    });
    thread_.join();
  }
  // After stop().
  void fill(RunReport& r) const {
    std::vector<float> lat;
    for (const auto& c : conns_) {
      if (c->slow) continue;
      r.frames_per_client.push_back(c->frames);
      r.bytes_per_client.push_back(c->bytes);
      r.sequence_errors_per_client.push_back(c->seq_errors);
      lat.insert(lat.end(), c->latency_ms.begin(), c->latency_ms.end());
    }
    r.clients_complete = complete_;
    r.slow_client_closed = slow_closed_;
    r.client_thread_cpu_s = thread_cpu_s_;
    r.latency.samples = lat.size();
    if (!lat.empty()) {
      std::sort(lat.begin(), lat.end());
      auto q = [&](double p) { return static_cast<double>(lat[std::min(lat.size() - 1, static_cast<std::size_t>(p * static_cast<double>(lat.size())))]); };
      r.latency.p50_ms = q(0.50);
      r.latency.p99_ms = q(0.99);
      r.latency.max_ms = static_cast<double>(lat.back());
    }
  }

 private:
  struct Conn {
    explicit Conn(asio::io_context& io) : sock(io) {}
    tcp::socket sock;
    bool v2 = false, slow = false, head_done = false, done = false, draining = false;
    std::string head;
    ChunkedDecoder chunks;
    rtcm::Deframer deframer;
    uint64_t frames = 0, bytes = 0, seq_errors = 0, next_seq = 0;
    std::vector<float> latency_ms;
    std::array<char, 16 * 1024> buf{};
  };

  void read(Conn& c) {
    c.sock.async_read_some(asio::buffer(c.buf), [this, &c](const asio::error_code& ec, std::size_t n) {
      if (ec) {
        if (c.slow) slow_closed_ = true;
        return;
      }
      on_bytes(c, std::string_view(c.buf.data(), n));
      if (!c.slow || c.draining) read(c);
    });
  }

  void on_bytes(Conn& c, std::string_view in) {
    if (c.draining) return;
    if (!c.head_done) {
      c.head.append(in);
      const auto e = c.head.find("\r\n\r\n");
      if (e == std::string::npos) return;
      c.head_done = true;
      const bool ok = c.head.rfind(c.v2 ? "HTTP/1.1 200" : "ICY 200 OK", 0) == 0;
      ++heads_;
      if (!ok) ++failed_;
      const std::string rest = c.head.substr(e + 4);
      c.head.clear();
      if (!rest.empty()) on_stream(c, rest);
      return;
    }
    on_stream(c, in);
  }

  void on_stream(Conn& c, std::string_view in) {
    if (c.slow) return;
    std::vector<uint8_t> bytes;
    if (c.v2) {
      if (!c.chunks.push(in, bytes)) ++c.seq_errors;
    } else {
      bytes.assign(in.begin(), in.end());
    }
    c.deframer.push(bytes);
    while (auto f = c.deframer.next()) {
      const int64_t t = now_ns();
      auto num = rtcm::message_number(*f);
      if (!num || *num != kLoadMessage || f->size() < 14) continue;
      uint32_t seq = 0;
      uint64_t stamp = 0;
      for (int i = 0; i < 4; ++i) seq = (seq << 8) | (*f)[2 + static_cast<std::size_t>(i)];
      for (int i = 0; i < 8; ++i) stamp = (stamp << 8) | (*f)[6 + static_cast<std::size_t>(i)];
      if (seq != c.next_seq) ++c.seq_errors;
      c.next_seq = static_cast<uint64_t>(seq) + 1;
      ++c.frames;
      c.bytes += f->size() + rtcm::kHeaderBytes + rtcm::kCrcBytes;
      c.latency_ms.push_back(static_cast<float>(static_cast<double>(t - static_cast<int64_t>(stamp)) * 1e-6));
    }
    check_complete(c);
  }

  void check_complete(Conn& c) {
    if (c.done || c.slow || !expected_) return;
    if (c.frames == *expected_ && c.seq_errors == 0 && c.bytes == *expected_ * frame_bytes_ && c.deframer.diagnostics().bytes_discarded == 0) {
      c.done = true;
      ++complete_;
    }
  }

  LoadOptions o_;
  uint64_t frame_bytes_;
  asio::io_context io_;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work_;
  std::vector<std::unique_ptr<Conn>> conns_;
  std::thread thread_;
  std::optional<uint64_t> expected_;
  std::atomic<int> heads_{0}, failed_{0}, complete_{0};
  std::atomic<bool> slow_closed_{false};
  double thread_cpu_s_ = 0;
};

template <class F>
bool wait_for(F f, double timeout_s) {
  const auto end = Clock::now() + std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000));
  while (Clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return f();
}

}  // namespace

gnss::Result<LoadReport> run_side_by_side(const LoadOptions& o) {
  if (o.frame_payload_bytes < 14 || o.frame_payload_bytes > static_cast<int>(rtcm::kMaxPayloadBytes))
    return gnss::Error{"ntrip load", "frame_payload_bytes must be 14..1023"};
  if (o.clients < 1 || o.frame_rate_hz <= 0 || o.duration_s <= 0) return gnss::Error{"ntrip load", "clients, rate and duration must be > 0"};
  // Both casters are forked before any thread of this process starts.
  auto a = spawn_caster(o);
  if (!a) return a.error();
  auto b = spawn_caster(o);
  if (!b) {
    finish_child(*a);
    return b.error();
  }
  LoadReport rep;
  rep.options = o;
  rep.reference.name = "reference";
  rep.with_slow.name = "with slow client";
  rep.with_slow.with_slow_client = true;
  rep.reference.clients = rep.with_slow.clients = o.clients;
  gnss::Status status;
  {
    ClientSet ca(a->port, o.clients, false, o), cb(b->port, o.clients, true, o);
    const bool answered = wait_for([&] { return ca.heads() == o.clients && cb.heads() == o.clients + 1; }, o.connect_timeout_s);
    if (!answered || ca.failed() || cb.failed()) {
      status = gnss::Error{"ntrip load", fmt::format("clients answered: {}/{} and {}/{} ({} and {} refused)", ca.heads(), o.clients,
                                                     cb.heads(), o.clients + 1, ca.failed(), cb.failed())};
    } else {
      const char go = 'g';
      write_all(a->to_child, &go, 1);
      write_all(b->to_child, &go, 1);
      const double t = o.duration_s + 30;
      if (!read_all(a->from_child, &rep.reference.caster, sizeof(CasterProcessReport), t) ||
          !read_all(b->from_child, &rep.with_slow.caster, sizeof(CasterProcessReport), t)) {
        status = gnss::Error{"ntrip load", "a caster process did not report"};
      } else {
        ca.expect(rep.reference.caster.frames_published);
        cb.expect(rep.with_slow.caster.frames_published);
        wait_for([&] { return ca.complete() == o.clients && cb.complete() == o.clients; }, o.drain_timeout_s);
        cb.drain_slow();
        wait_for([&] { return cb.slow_closed(); }, 5.0);
      }
    }
    ca.stop();
    cb.stop();
    ca.fill(rep.reference);
    cb.fill(rep.with_slow);
  }
  rep.reference.expected_bytes_per_client = rep.reference.caster.frames_published * (static_cast<uint64_t>(o.frame_payload_bytes) + 6);
  rep.with_slow.expected_bytes_per_client = rep.with_slow.caster.frames_published * (static_cast<uint64_t>(o.frame_payload_bytes) + 6);
  finish_child(*a);
  finish_child(*b);
  if (!status) return status.error();
  return rep;
}

double p99_bound_ms(const LoadReport& r) {
  return std::max(kP99Factor * r.reference.latency.p99_ms, r.reference.latency.p99_ms + kP99SlackMs);
}

std::vector<std::string> load_failures(const LoadReport& r) {
  std::vector<std::string> f;
  for (const RunReport* run : {&r.reference, &r.with_slow}) {
    if (run->caster.frames_published == 0) f.push_back(run->name + ": no frame published");
    if (run->clients_complete != run->clients)
      f.push_back(fmt::format("{}: {} of {} clients received every frame in order", run->name, run->clients_complete, run->clients));
  }
  if (r.reference.caster.evicted_slow != 0) f.push_back(fmt::format("reference: {} clients evicted", r.reference.caster.evicted_slow));
  if (r.with_slow.caster.evicted_slow != 1) f.push_back(fmt::format("with slow client: evicted_slow={} (want 1)", r.with_slow.caster.evicted_slow));
  if (!r.with_slow.slow_client_closed) f.push_back("with slow client: the slow client's connection was not closed");
  if (r.with_slow.latency.p99_ms > p99_bound_ms(r))
    f.push_back(fmt::format("with slow client: latency p99 {:.3f} ms > bound {:.3f} ms (reference p99 {:.3f} ms)", r.with_slow.latency.p99_ms,
                            p99_bound_ms(r), r.reference.latency.p99_ms));
  return f;
}

std::string format_report(const LoadReport& r) {
  const auto& o = r.options;
  std::string s = fmt::format(
      "ntrip load: {} clients per caster (half v1, half v2 chunked), {:.0f} s, {:g} Hz x {} B frames, queue {} KiB, SO_SNDBUF {} KiB\n",
      o.clients, o.duration_s, o.frame_rate_hz, o.frame_payload_bytes + 6, o.client_queue_max_bytes / 1024, o.socket_send_buffer_bytes / 1024);
  for (const RunReport* run : {&r.reference, &r.with_slow}) {
    const auto& c = run->caster;
    uint64_t min_frames = UINT64_MAX, seq_err = 0;
    for (auto f : run->frames_per_client) min_frames = std::min(min_frames, f);
    for (auto e : run->sequence_errors_per_client) seq_err += e;
    const double n = static_cast<double>(run->clients);
    const double cpu_pct = 100.0 * c.cpu_s / std::max(c.publish_window_s, 1e-9);
    s += fmt::format(
        "  {:<17} frames={} complete_clients={}/{} min_frames={} sequence_errors={} latency_ms p50={:.3f} p99={:.3f} max={:.3f} "
        "(n={}) evicted_slow={} slow_closed={}\n",
        run->name, c.frames_published, run->clients_complete, run->clients, min_frames == UINT64_MAX ? 0 : min_frames, seq_err,
        run->latency.p50_ms, run->latency.p99_ms, run->latency.max_ms, run->latency.samples, c.evicted_slow,
        run->with_slow_client ? (run->slow_client_closed ? "yes" : "no") : "-");
    s += fmt::format(
        "  {:<17} caster cpu={:.2f} s ({:.2f} % of a core; {:.4f} %/client; {:.2f} us per frame per client) "
        "rss KiB: baseline={} idle_clients={} end={} hwm={} -> {:.1f} KiB/client idle, {:.1f} KiB/client at end; "
        "longest publish()={:.1f} us; client thread cpu={:.2f} s\n",
        "", c.cpu_s, cpu_pct, cpu_pct / n, 1e6 * c.cpu_s / std::max(1.0, static_cast<double>(c.frames_published) * n),
        c.rss_baseline_kib, c.rss_idle_clients_kib, c.rss_end_kib, c.hwm_kib,
        static_cast<double>(c.rss_idle_clients_kib - c.rss_baseline_kib) / n, static_cast<double>(c.rss_end_kib - c.rss_baseline_kib) / n,
        c.max_publish_call_us, run->client_thread_cpu_s);
  }
  return s;
}

}  // namespace ldrn::server::ntrip
