#include "ldrn_server/ntrip/caster.hpp"

#include <fmt/format.h>

#include <asio.hpp>
#include <asio/ssl.hpp>
#include <chrono>
#include <deque>
#include <map>
#include <set>
#include <thread>

namespace ldrn::server::ntrip {

using asio::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {
constexpr std::size_t kReadChunk = 16 * 1024;
constexpr std::size_t kMaxGgaLineBytes = 256;
}  // namespace

class Session;

struct Caster::Impl : std::enable_shared_from_this<Caster::Impl> {
  Impl(CasterOptions o, UploadSink s, ReferenceTime r)
      : opt(std::move(o)), sink(std::move(s)), ref(std::move(r)), acceptor(io), ssl(asio::ssl::context::tls_server) {}

  CasterOptions opt;
  UploadSink sink;
  ReferenceTime ref;
  asio::io_context io;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  tcp::acceptor acceptor;
  asio::ssl::context ssl;
  bool use_tls = false;
  std::thread thread;
  CasterStats stats;

  struct Mount {
    MountInfo info;
    Clock::time_point last_publish{};
    bool published = false;
  };
  std::map<std::string, Mount> mounts;
  std::set<std::shared_ptr<Session>> sessions;
  std::map<std::string, std::set<Session*>> subscribers;  // mount -> sessions streaming it
  std::map<std::string, std::size_t> per_address;
  std::set<std::string> active_uploads;

  void accept();
  void do_publish(const std::string& mount, std::shared_ptr<const std::string> raw);
  std::string sourcetable() const;
  char auth_char() const { return opt.users ? 'B' : 'N'; }
  std::optional<std::string> nearest(const gnss::Vec3& r, const std::string& current) const;
  void subscribe(Session* s, const std::string& mount);
  void unsubscribe(Session* s);
  void closed(const std::shared_ptr<Session>& s);
};

// One connection. Lives on the caster thread only.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(Caster::Impl& c, tcp::socket sock, std::string peer, std::string address)
      : c_(c), peer_(std::move(peer)), address_(std::move(address)), timer_(c.io) {
    if (c.use_tls) tls_ = std::make_unique<asio::ssl::stream<tcp::socket>>(std::move(sock), c.ssl);
    else plain_ = std::make_unique<tcp::socket>(std::move(sock));
  }

  void start() {
    arm_timer(c_.opt.request_timeout_s, "request timeout");
    if (tls_) {
      auto self = shared_from_this();
      tls_->async_handshake(asio::ssl::stream_base::server, [self](const asio::error_code& ec) {
        if (ec) return self->close();
        self->read();
      });
    } else {
      read();
    }
  }

  // Queue bytes; false (and the session closed) when the bounded queue would overflow.
  // `chunked` is the same bytes as one HTTP chunk (v2 clients), made once per publish.
  void deliver(const std::shared_ptr<const std::string>& raw, const std::shared_ptr<const std::string>& chunked) {
    if (closed_) return;
    std::shared_ptr<const std::string> b = version_ == Version::kV2 ? chunked : raw;
    if (queued_bytes_ + b->size() > c_.opt.client_queue_max_bytes) {
      ++c_.stats.evicted_slow;
      return close();
    }
    queued_bytes_ += b->size();
    queue_.push_back(std::move(b));
    if (!writing_) write_next();
  }

  void close() {
    if (closed_) return;
    closed_ = true;
    timer_.cancel();
    asio::error_code ec;
    if (tls_) tls_->lowest_layer().close(ec);
    else plain_->close(ec);
    c_.closed(shared_from_this());
  }

  const std::string& address() const { return address_; }
  const std::string& mount() const { return current_mount_; }
  bool near() const { return near_; }
  void set_mount(const std::string& m) { current_mount_ = m; }
  bool counted_client = false;
  bool is_upload = false;
  std::string upload_mount;

 private:
  template <class F>
  void with_stream(F&& f) {
    if (tls_) f(*tls_);
    else f(*plain_);
  }

  void arm_timer(double seconds, const char* why) {
    timer_.expires_after(std::chrono::milliseconds(static_cast<int64_t>(seconds * 1000)));
    auto self = shared_from_this();
    timer_.async_wait([self, why](const asio::error_code& ec) {
      if (ec) return;
      if (std::string(why) == "near gga") ++self->c_.stats.near_no_gga;
      else ++self->c_.stats.timeouts;
      self->close();
    });
  }

  void read() {
    if (closed_) return;
    auto self = shared_from_this();
    with_stream([&](auto& s) {
      s.async_read_some(asio::buffer(rbuf_), [self](const asio::error_code& ec, std::size_t n) {
        if (ec) return self->on_eof();
        self->on_bytes(std::string_view(self->rbuf_.data(), n));
        if (!self->closed_) self->read();
      });
    });
  }

  void on_eof() {
    if (is_upload && !closed_) {
      if (auto e = dec_->flush()) {
        UploadEvent ev{UploadEvent::Kind::kData, upload_mount, peer_, {}, {}};
        ev.data.epochs.push_back(std::move(*e));
        c_.sink(std::move(ev));
      }
      c_.sink(UploadEvent{UploadEvent::Kind::kEnd, upload_mount, peer_, {}, {}});
    }
    close();
  }

  void on_bytes(std::string_view in) {
    if (state_ == State::kHead) {
      head_.append(in);
      auto end = find_head_end(head_);
      if (!end) return refuse(Version::kV1, 400, end.error().message(), false);
      if (!*end) return;
      auto req = parse_request(std::string_view(head_).substr(0, **end));
      const bool source = head_.rfind("SOURCE", 0) == 0;
      const std::string rest = head_.substr(**end);
      head_.clear();
      if (!req) return refuse(Version::kV1, 400, req.error().message(), source);
      timer_.cancel();
      on_request(*req);
      if (!closed_ && !rest.empty()) on_bytes(rest);
      return;
    }
    if (state_ == State::kUpload) return on_upload_bytes(in);
    if (state_ == State::kStream) return on_client_data(in);
  }

  void refuse(Version v, int status, const std::string& why, bool v1_source, const std::string& realm = "") {
    if (status == 400) ++c_.stats.bad_requests;
    if (status == 401) ++c_.stats.auth_failures;
    if (status == 404) ++c_.stats.not_found;
    if (status == 503) ++c_.stats.refused_limits;
    version_ = Version::kV1;  // the response is not chunked
    send_and_close(error_response(v, status, c_.opt.server_name, why, realm, v1_source));
  }

  void send_and_close(std::string bytes) {
    state_ = State::kClosing;
    deliver_raw(std::move(bytes));
    close_after_write_ = true;
  }

  void deliver_raw(std::string bytes) {
    auto b = std::make_shared<const std::string>(std::move(bytes));
    queued_bytes_ += b->size();
    queue_.push_back(std::move(b));
    if (!writing_) write_next();
  }

  void write_next() {
    if (closed_) return;
    if (queue_.empty()) {
      writing_ = false;
      if (close_after_write_) graceful_close();
      return;
    }
    writing_ = true;
    auto self = shared_from_this();
    auto b = queue_.front();
    with_stream([&](auto& s) {
      asio::async_write(s, asio::buffer(*b), [self, b](const asio::error_code& ec, std::size_t n) {
        if (ec) return self->close();
        self->c_.stats.bytes_sent += n;
        self->queued_bytes_ -= b->size();
        self->queue_.pop_front();
        self->write_next();
      });
    });
  }

  void graceful_close() {
    if (tls_) {
      auto self = shared_from_this();
      tls_->async_shutdown([self](const asio::error_code&) { self->close(); });
      return;
    }
    asio::error_code ec;
    plain_->shutdown(tcp::socket::shutdown_send, ec);
    close();
  }

  void on_request(const Request& r) {
    const Version v = r.version;
    const bool v1_source = r.kind == RequestKind::kUpload && v == Version::kV1;
    if (r.kind == RequestKind::kSourcetable) return send_sourcetable(v);
    if (r.kind == RequestKind::kUpload) return start_upload(r, v1_source);
    // Stream.
    const bool near = r.mountpoint == c_.opt.near_mountpoint;
    if (!near && !c_.mounts.count(r.mountpoint)) {
      if (v == Version::kV1) return send_sourcetable(v);  // NTRIP 1.0: unknown mountpoint -> table
      return refuse(v, 404, fmt::format("mountpoint '{}' not found", r.mountpoint), false);
    }
    if (c_.opt.users) {
      if (!r.credentials) return refuse(v, 401, "credentials required", false, r.mountpoint);
      if (!c_.opt.users->may_read(r.credentials->user, r.credentials->password, r.mountpoint))
        return refuse(v, 401, "bad user name or password for this mountpoint", false, r.mountpoint);
    }
    if (!admit()) return refuse(v, 503, "too many clients", false);
    ++c_.stats.streams_served;
    deliver_raw(stream_ok(v, c_.opt.server_name));
    version_ = v;
    state_ = State::kStream;
    if (near) {
      near_ = true;
      arm_timer(c_.opt.near_gga_timeout_s, "near gga");
      if (r.gga) on_gga(*r.gga);
    } else {
      subscribe_to(r.mountpoint);
    }
  }

  bool admit() {
    if (c_.stats.clients_now >= c_.opt.max_clients) return false;
    auto& n = c_.per_address[address_];
    if (n >= c_.opt.max_clients_per_address) return false;
    ++n;
    ++c_.stats.clients_now;
    counted_client = true;
    return true;
  }

  void subscribe_to(const std::string& mount) {
    c_.subscribe(this, mount);
    auto it = c_.mounts.find(mount);
    if (it != c_.mounts.end() && !it->second.info.header.empty()) {
      const auto& h = it->second.info.header;
      deliver(std::make_shared<const std::string>(h.begin(), h.end()), std::make_shared<const std::string>(chunk(h)));
    }
  }

  void send_sourcetable(Version v) {
    ++c_.stats.sourcetables_served;
    send_and_close(sourcetable_response(v, c_.opt.server_name, c_.sourcetable()));
  }

  // Client -> caster bytes on a stream: GGA lines (NEAR), anything else ignored.
  void on_client_data(std::string_view in) {
    for (char ch : in) {
      if (ch == '\n' || ch == '\r') {
        if (line_.size() > 6 && line_[0] == '$' && line_.compare(3, 3, "GGA") == 0) on_gga(line_);
        line_.clear();
      } else if (line_.size() < kMaxGgaLineBytes) {
        line_ += ch;
      }
    }
  }

  void on_gga(const std::string& s) {
    if (!near_) return;
    auto g = parse_gga(s);
    if (!g) return;  // a rover without a fix yet: keep waiting (the GGA timeout still runs)
    const auto r = gnss::ecef_from_geodetic(*g);
    auto best = c_.nearest(r, current_mount_);
    if (!best) return;
    timer_.cancel();
    arm_timer(c_.opt.near_gga_timeout_s, "near gga");
    if (*best == current_mount_) return;
    if (!current_mount_.empty()) ++c_.stats.near_switches;
    subscribe_to(*best);
  }

  void start_upload(const Request& r, bool v1_source) {
    const Version v = r.version;
    if (c_.opt.users) {
      const bool ok = v1_source ? c_.opt.users->may_upload_v1(r.source_password.value_or(""), r.mountpoint)
                                : (r.credentials && c_.opt.users->may_upload(r.credentials->user, r.credentials->password, r.mountpoint));
      if (!ok) return refuse(v, 401, "not allowed to upload to this mountpoint", v1_source, r.mountpoint);
    }
    if (r.mountpoint == c_.opt.near_mountpoint) return refuse(v, 409, "NEAR is not a station mountpoint", v1_source);
    if (c_.active_uploads.count(r.mountpoint)) return refuse(v, 409, "mountpoint already has a source", v1_source);
    if (c_.active_uploads.size() >= c_.opt.max_uploads) return refuse(v, 503, "too many uploads", v1_source);
    if (auto s = c_.sink(UploadEvent{UploadEvent::Kind::kStart, r.mountpoint, peer_, {}, {}}); !s) {
      ++c_.stats.uploads_rejected;
      return refuse(v, 409, s.error().message(), v1_source);
    }
    ++c_.stats.uploads_accepted;
    c_.active_uploads.insert(r.mountpoint);
    is_upload = true;
    upload_mount = r.mountpoint;
    chunked_ = r.chunked_body;
    dec_ = std::make_unique<UploadDecoder>(r.mountpoint);
    state_ = State::kUpload;
    deliver_raw(upload_ok(v, c_.opt.server_name));
  }

  void on_upload_bytes(std::string_view in) {
    c_.stats.upload_bytes += in.size();
    std::vector<uint8_t> bytes;
    if (chunked_) {
      if (auto s = chunks_.push(in, bytes); !s) return upload_error(s.error().message());
    } else {
      bytes.assign(in.begin(), in.end());
    }
    auto out = dec_->push(bytes, c_.ref());
    if (!out) return upload_error(out.error().message());
    if (!out->epochs.empty() || out->position || out->descriptors || !out->ephemerides.empty())
      c_.sink(UploadEvent{UploadEvent::Kind::kData, upload_mount, peer_, std::move(*out), {}});
    if (chunked_ && chunks_.finished()) on_eof();
  }

  void upload_error(const std::string& why) {
    ++c_.stats.uploads_rejected;
    c_.sink(UploadEvent{UploadEvent::Kind::kError, upload_mount, peer_, {}, why});
    close();
  }

  enum class State { kHead, kStream, kUpload, kClosing };
  Caster::Impl& c_;
  std::string peer_, address_;
  std::unique_ptr<tcp::socket> plain_;
  std::unique_ptr<asio::ssl::stream<tcp::socket>> tls_;
  asio::steady_timer timer_;
  std::array<char, kReadChunk> rbuf_{};
  std::string head_, line_;
  State state_ = State::kHead;
  Version version_ = Version::kV1;
  std::deque<std::shared_ptr<const std::string>> queue_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false, closed_ = false, close_after_write_ = false, near_ = false, chunked_ = false;
  std::string current_mount_;
  std::unique_ptr<UploadDecoder> dec_;
  ChunkedDecoder chunks_;
};

void Caster::Impl::accept() {
  auto self = shared_from_this();
  acceptor.async_accept([self](const asio::error_code& ec, tcp::socket sock) {
    if (ec) {
      if (ec == asio::error::operation_aborted || !self->acceptor.is_open()) return;
      return self->accept();
    }
    ++self->stats.connections;
    asio::error_code e2;
    const auto ep = sock.remote_endpoint(e2);
    const std::string addr = e2 ? "?" : ep.address().to_string();
    const std::string peer = e2 ? "?" : fmt::format("{}:{}", addr, ep.port());
    sock.set_option(tcp::no_delay(true), e2);
    if (self->opt.socket_send_buffer_bytes > 0)
      sock.set_option(asio::socket_base::send_buffer_size(self->opt.socket_send_buffer_bytes), e2);
    auto s = std::make_shared<Session>(*self, std::move(sock), peer, addr);
    self->sessions.insert(s);
    s->start();
    self->accept();
  });
}

void Caster::Impl::subscribe(Session* s, const std::string& mount) {
  unsubscribe(s);
  subscribers[mount].insert(s);
  s->set_mount(mount);
}

void Caster::Impl::unsubscribe(Session* s) {
  if (s->mount().empty()) return;
  auto it = subscribers.find(s->mount());
  if (it != subscribers.end()) {
    it->second.erase(s);
    if (it->second.empty()) subscribers.erase(it);
  }
  s->set_mount("");
}

void Caster::Impl::closed(const std::shared_ptr<Session>& s) {
  unsubscribe(s.get());
  if (s->counted_client) {
    --stats.clients_now;
    if (auto it = per_address.find(s->address()); it != per_address.end() && --it->second == 0) per_address.erase(it);
    s->counted_client = false;
  }
  if (s->is_upload) active_uploads.erase(s->upload_mount);
  // Erase after the handlers holding it return (they keep their own shared_ptr).
  sessions.erase(s);
}

void Caster::Impl::do_publish(const std::string& mount, std::shared_ptr<const std::string> raw) {
  std::shared_ptr<const std::string> chunked;
  ++stats.frames_published;
  if (auto m = mounts.find(mount); m != mounts.end()) {
    m->second.last_publish = Clock::now();
    m->second.published = true;
  }
  auto it = subscribers.find(mount);
  if (it == subscribers.end()) return;
  // deliver() may close (evict) a session, which edits the set: iterate over a copy.
  const std::vector<Session*> subs(it->second.begin(), it->second.end());
  chunked = std::make_shared<const std::string>(
      chunk(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(raw->data()), raw->size())));
  for (Session* s : subs) s->deliver(raw, chunked);
}

std::optional<std::string> Caster::Impl::nearest(const gnss::Vec3& r, const std::string& current) const {
  const auto now = Clock::now();
  const auto silent = std::chrono::milliseconds(static_cast<int64_t>(opt.near_station_silent_s * 1000));
  std::optional<std::string> best;
  double best_d = 0, current_d = -1;
  for (const auto& [name, m] : mounts) {
    if (!m.published || now - m.last_publish > silent || m.info.arp_ecef_m.norm() < 1e6) continue;
    const double d = (m.info.arp_ecef_m - r).norm();
    if (name == current) current_d = d;
    if (!best || d < best_d) best = name, best_d = d;
  }
  if (current_d >= 0 && best && *best != current && current_d - best_d <= opt.near_switch_margin_m) return current;
  return best;
}

std::string Caster::Impl::sourcetable() const {
  std::vector<StrRecord> str;
  gnss::Vec3 mean{0, 0, 0};
  int n = 0;
  for (const auto& [name, m] : mounts) {
    StrRecord r = m.info.str;
    r.mountpoint = name;
    r.authentication = auth_char();
    str.push_back(r);
    if (m.info.arp_ecef_m.norm() > 1e6) mean += m.info.arp_ecef_m, ++n;
  }
  StrRecord near;
  near.mountpoint = opt.near_mountpoint;
  near.identifier = "nearest station";
  near.format_details = str.empty() ? "" : str.front().format_details;
  near.nav_system = str.empty() ? "" : str.front().nav_system;
  near.nmea = true;
  near.network_solution = false;
  near.authentication = auth_char();
  near.misc = "station chosen from the rover's GGA";
  CasRecord cas = opt.cas;
  if (n > 0) {
    const auto g = gnss::geodetic_from_ecef(mean / n);
    near.lat_deg = cas.lat_deg = g.lat_rad * 180.0 / M_PI;
    near.lon_deg = cas.lon_deg = g.lon_rad * 180.0 / M_PI;
  }
  str.push_back(near);
  NetRecord net = opt.net;
  net.authentication = auth_char();
  return format_sourcetable({cas}, {net}, str);
}

Caster::Caster(CasterOptions o, UploadSink sink, ReferenceTime ref)
    : impl_(std::make_shared<Impl>(std::move(o), std::move(sink), std::move(ref))) {}

Caster::~Caster() { stop(); }

gnss::Result<int> Caster::start() {
  auto& c = *impl_;
  const std::string where = fmt::format("ntrip caster {}:{}", c.opt.bind, c.opt.port);
  if (!c.opt.tls_cert.empty() || !c.opt.tls_key.empty()) {
    if (c.opt.tls_cert.empty() || c.opt.tls_key.empty()) return gnss::Error{where, "tls_cert and tls_key go together"};
    asio::error_code ec;
    c.ssl.set_options(asio::ssl::context::default_workarounds | asio::ssl::context::no_sslv2 |
                      asio::ssl::context::no_sslv3 | asio::ssl::context::no_tlsv1 | asio::ssl::context::no_tlsv1_1);
    c.ssl.use_certificate_chain_file(c.opt.tls_cert, ec);
    if (ec) return gnss::Error{c.opt.tls_cert, "TLS certificate: " + ec.message()};
    c.ssl.use_private_key_file(c.opt.tls_key, asio::ssl::context::pem, ec);
    if (ec) return gnss::Error{c.opt.tls_key, "TLS key: " + ec.message()};
    c.use_tls = true;
  }
  asio::error_code ec;
  const auto addr = asio::ip::make_address(c.opt.bind, ec);
  if (ec) return gnss::Error{where, "bind address: " + ec.message()};
  tcp::endpoint ep(addr, static_cast<unsigned short>(c.opt.port));
  c.acceptor.open(ep.protocol(), ec);
  if (!ec) c.acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) c.acceptor.bind(ep, ec);
  if (!ec) c.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) return gnss::Error{where, ec.message()};
  const int port = c.acceptor.local_endpoint().port();
  c.work.emplace(asio::make_work_guard(c.io));
  c.accept();
  c.thread = std::thread([impl = impl_] { impl->io.run(); });
  return port;
}

void Caster::stop() {
  auto& c = *impl_;
  if (!c.thread.joinable()) return;
  asio::post(c.io, [impl = impl_] {
    asio::error_code ec;
    impl->acceptor.close(ec);
    auto all = impl->sessions;
    for (const auto& s : all) s->close();
    impl->work.reset();
  });
  c.thread.join();
  c.io.stop();
}

void Caster::set_mount(MountInfo m) {
  asio::post(impl_->io, [impl = impl_, m = std::move(m)]() mutable {
    auto& slot = impl->mounts[m.name];
    slot.info = std::move(m);
  });
}

void Caster::remove_mount(const std::string& name) {
  asio::post(impl_->io, [impl = impl_, name] {
    impl->mounts.erase(name);
    auto it = impl->subscribers.find(name);
    if (it == impl->subscribers.end()) return;
    // Its clients: closed (a rover learns at once that the source is gone); NEAR clients stay and
    // move to the nearest remaining station with their next GGA.
    const std::vector<Session*> subs(it->second.begin(), it->second.end());
    for (Session* s : subs) {
      if (s->near()) impl->unsubscribe(s);
      else s->close();
    }
  });
}

void Caster::publish(const std::string& mount, std::vector<uint8_t> bytes) {
  if (bytes.empty()) return;
  auto raw = std::make_shared<const std::string>(bytes.begin(), bytes.end());
  asio::post(impl_->io, [impl = impl_, mount, raw] { impl->do_publish(mount, raw); });
}

const CasterStats& Caster::stats() const { return impl_->stats; }
bool Caster::tls() const { return impl_->use_tls; }

}  // namespace ldrn::server::ntrip
