#include "ldrn_station/push/ntrip_push.hpp"

#include <fmt/format.h>

#include <array>
#include <asio.hpp>
#include <chrono>
#include <deque>
#include <optional>
#include <thread>

#include "common/ntrip/http_text.hpp"

namespace ldrn::station {

using asio::ip::tcp;

namespace {
std::chrono::milliseconds ms(double s) { return std::chrono::milliseconds(static_cast<int64_t>(s * 1000)); }

struct Wire {
  std::string bytes;         // as written (v2: a chunk)
  std::size_t payload = 0;   // RTCM bytes in it
};
}  // namespace

struct NtripPushClient::Impl : std::enable_shared_from_this<NtripPushClient::Impl> {
  explicit Impl(NtripPushOptions o) : opt(std::move(o)), resolver(io), connect_timer(io), reconnect_timer(io), stop_timer(io) {}

  // One connection attempt; handlers of an older one see conn != current and do nothing.
  struct Conn {
    explicit Conn(asio::io_context& io) : sock(io) {}
    tcp::socket sock;
    std::string answer;
    std::array<char, 4096> buf{};
  };

  NtripPushOptions opt;
  std::string request;
  asio::io_context io;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  tcp::resolver resolver;
  asio::steady_timer connect_timer, reconnect_timer, stop_timer;
  std::thread thread;
  NtripPushStats stats;
  mutable std::mutex err_mu;
  std::string last_error;

  std::shared_ptr<Conn> conn;
  bool streaming = false, stopping = false, writing = false;
  std::deque<Wire> queue;
  std::size_t queued = 0;
  std::vector<uint8_t> header;

  bool v2() const { return opt.request.version == ntrip::PushVersion::kV2; }
  std::string where() const { return fmt::format("ntrip push {}:{}/{}", opt.request.host, opt.request.port, opt.request.mountpoint); }
  void log(const std::string& s) const {
    if (opt.log) opt.log(where() + ": " + s);
  }
  void set_error(const std::string& s) {
    std::lock_guard lk(err_mu);
    last_error = s;
  }

  Wire wire(const std::vector<uint8_t>& b) const {
    Wire w;
    w.payload = b.size();
    w.bytes = v2() ? ntrip::chunk(b) : std::string(b.begin(), b.end());
    return w;
  }

  void connect() {
    if (stopping) return;
    auto c = std::make_shared<Conn>(io);
    conn = c;
    auto self = shared_from_this();
    connect_timer.expires_after(ms(opt.connect_timeout_s));
    connect_timer.async_wait([self, c](const asio::error_code& ec) {
      if (!ec && c == self->conn && !self->streaming) self->fail(c, "no answer within connect_timeout_s");
    });
    resolver.async_resolve(opt.request.host, std::to_string(opt.request.port),
                           [self, c](const asio::error_code& ec, tcp::resolver::results_type r) {
      if (c != self->conn) return;
      if (ec) return self->fail(c, "resolve: " + ec.message());
      asio::async_connect(c->sock, r, [self, c](const asio::error_code& ec2, const tcp::endpoint&) {
        if (c != self->conn) return;
        if (ec2) return self->fail(c, "connect: " + ec2.message());
        asio::error_code e;
        c->sock.set_option(tcp::no_delay(true), e);
        asio::async_write(c->sock, asio::buffer(self->request), [self, c](const asio::error_code& ec3, std::size_t) {
          if (c != self->conn) return;
          if (ec3) return self->fail(c, "request: " + ec3.message());
          self->read_answer(c);
        });
      });
    });
  }

  void read_answer(const std::shared_ptr<Conn>& c) {
    auto self = shared_from_this();
    c->sock.async_read_some(asio::buffer(c->buf), [self, c](const asio::error_code& ec, std::size_t n) {
      if (c != self->conn) return;
      if (ec) return self->fail(c, "closed before answering: " + ec.message());
      c->answer.append(c->buf.data(), n);
      const auto a = ntrip::parse_push_answer(self->opt.request.version, c->answer);
      if (a.kind == ntrip::PushAnswerKind::kIncomplete) return self->read_answer(c);
      if (a.kind == ntrip::PushAnswerKind::kRefused) {
        ++self->stats.refusals;
        return self->fail(c, "refused: " + a.status_line, false);
      }
      self->accepted(c);
    });
  }

  void accepted(const std::shared_ptr<Conn>& c) {
    connect_timer.cancel();
    streaming = true;
    stats.connected = true;
    ++stats.connects;
    log("accepted");
    if (!header.empty()) {
      Wire w = wire(header);
      queued += w.bytes.size();
      queue.push_front(std::move(w));
    }
    write_next();
    read_discard(c);
  }

  // The caster sends nothing to a source; a read completes only at the close (or on junk).
  void read_discard(const std::shared_ptr<Conn>& c) {
    auto self = shared_from_this();
    c->sock.async_read_some(asio::buffer(c->buf), [self, c](const asio::error_code& ec, std::size_t) {
      if (c != self->conn) return;
      if (ec) return self->fail(c, "connection closed by the caster: " + ec.message());
      self->read_discard(c);
    });
  }

  void write_next() {
    if (writing || !conn) return;
    if (queue.empty()) {
      if (stopping) finish();
      return;
    }
    writing = true;
    auto self = shared_from_this();
    auto c = conn;
    asio::async_write(c->sock, asio::buffer(queue.front().bytes), [self, c](const asio::error_code& ec, std::size_t) {
      if (c != self->conn) return;
      self->writing = false;
      if (ec) return self->fail(c, "write: " + ec.message());
      self->stats.bytes_sent += self->queue.front().payload;
      self->queued -= self->queue.front().bytes.size();
      self->queue.pop_front();
      self->write_next();
    });
  }

  void offer(std::vector<uint8_t> b) {
    if (!streaming || stopping) {
      stats.bytes_dropped += b.size();
      ++stats.sends_dropped;
      return;
    }
    Wire w = wire(b);
    if (queued + w.bytes.size() > opt.queue_max_bytes) {
      stats.bytes_dropped += b.size();
      ++stats.sends_dropped;
      return;
    }
    queued += w.bytes.size();
    queue.push_back(std::move(w));
    write_next();
  }

  void close_conn() {
    if (!conn) return;
    asio::error_code ec;
    conn->sock.close(ec);
    conn.reset();
    resolver.cancel();
    connect_timer.cancel();
    streaming = writing = false;
    stats.connected = false;
    queue.clear();
    queued = 0;
  }

  void fail(const std::shared_ptr<Conn>& c, const std::string& why, bool count_failure = true) {
    if (c != conn) return;
    if (count_failure) ++stats.failures;
    set_error(why);
    log(why + (stopping ? "" : fmt::format("; reconnecting in {:g} s", opt.reconnect_interval_s)));
    close_conn();
    if (stopping) return;
    auto self = shared_from_this();
    reconnect_timer.expires_after(ms(opt.reconnect_interval_s));
    reconnect_timer.async_wait([self](const asio::error_code& ec) {
      if (!ec) self->connect();
    });
  }

  // Stopping with an empty queue: the v2 last chunk, then close.
  void finish() {
    if (!conn) return;
    auto self = shared_from_this();
    auto c = conn;
    if (v2() && streaming) {
      auto end = std::make_shared<std::string>(ntrip::last_chunk());
      streaming = false;
      asio::async_write(c->sock, asio::buffer(*end), [self, c, end](const asio::error_code&, std::size_t) {
        asio::error_code e;
        c->sock.shutdown(tcp::socket::shutdown_send, e);
        if (c == self->conn) self->close_conn();
        self->stop_timer.cancel();
      });
      return;
    }
    asio::error_code e;
    c->sock.shutdown(tcp::socket::shutdown_send, e);
    close_conn();
    stop_timer.cancel();
  }
};

NtripPushClient::NtripPushClient(NtripPushOptions o) : impl_(std::make_shared<Impl>(std::move(o))) {}

NtripPushClient::~NtripPushClient() { stop(); }

gnss::Status NtripPushClient::start() {
  auto req = ntrip::format_push_request(impl_->opt.request);
  if (!req) return req.error();
  impl_->request = std::move(*req);
  impl_->work.emplace(asio::make_work_guard(impl_->io));
  asio::post(impl_->io, [impl = impl_] { impl->connect(); });
  impl_->thread = std::thread([impl = impl_] { impl->io.run(); });
  return {};
}

void NtripPushClient::set_header(std::vector<uint8_t> frames) {
  asio::post(impl_->io, [impl = impl_, f = std::move(frames)]() mutable { impl->header = std::move(f); });
}

void NtripPushClient::send(std::vector<uint8_t> frames) {
  if (frames.empty()) return;
  asio::post(impl_->io, [impl = impl_, f = std::move(frames)]() mutable { impl->offer(std::move(f)); });
}

void NtripPushClient::stop() {
  auto& c = *impl_;
  if (!c.thread.joinable()) return;
  asio::post(c.io, [impl = impl_] {
    impl->stopping = true;
    impl->reconnect_timer.cancel();
    if (impl->streaming) {
      impl->stop_timer.expires_after(ms(impl->opt.stop_timeout_s));
      impl->stop_timer.async_wait([impl](const asio::error_code& ec) {
        if (!ec) impl->close_conn();
      });
      impl->write_next();
    } else {
      impl->close_conn();
    }
    impl->work.reset();
  });
  c.thread.join();
}

const NtripPushStats& NtripPushClient::stats() const { return impl_->stats; }

std::string NtripPushClient::last_error() const {
  std::lock_guard lk(impl_->err_mu);
  return impl_->last_error;
}

}  // namespace ldrn::station
