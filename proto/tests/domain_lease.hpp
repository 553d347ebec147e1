#pragma once
// DomainLease: a DDS domain id that no other test on this machine uses while the lease lives, so
// that concurrent test runs (two ctest invocations, CI beside a developer, ctest -j) never share a
// domain on lo. Domain N is taken by an exclusive non-blocking flock() on /tmp/ldrn-dds-domain-N.lock
// (always /tmp, not $TMPDIR: every run on the machine must see the same files). The file is created
// if missing and never deleted; the kernel drops the lock when the last descriptor closes, also
// when the process dies. The descriptor is deliberately inherited by the programs a test spawns
// (no O_CLOEXEC): a domain stays taken while any of them still runs, even if the test crashed.
//
// Range 50..99. Cyclone DDS ports for domain D (deploy/dds/loopback.xml keeps the default
// Discovery/Ports: Base 7400, DomainGain 250, ParticipantGain 2, offsets 0/1/10/11) are
// 7400 + 250 D + {0, 1} and 7400 + 250 D + {10, 11} + 2 PI with ParticipantIndex PI up to
// MaxAutoParticipantIndex 100, i.e. up to 7400 + 250 D + 211. For D = 99 that is 32361: every
// well-known port of the range stays below the kernel's ephemeral range (32768..60999 by default), from
// which Cyclone takes each participant's extra unicast port, so no process's ephemeral socket can
// sit on a test domain's port. The range also avoids domain 0 (deployments), 40/41 (the bench
// defaults, tests/dds/bench) and 100..199 (deploy/experiment.sh).
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace ldrn::testing {

class DomainLease {
 public:
  static constexpr uint32_t kFirst = 50;
  static constexpr uint32_t kLast = 99;

  static std::string lock_path(uint32_t domain) { return "/tmp/ldrn-dds-domain-" + std::to_string(domain) + ".lock"; }

  // The first domain of [first, last] whose lock nobody holds; nullopt when all are taken.
  static std::optional<DomainLease> try_acquire(uint32_t first = kFirst, uint32_t last = kLast) {
    for (uint32_t d = first; d <= last; ++d) {
      const std::string path = lock_path(d);
      int fd = ::open(path.c_str(), O_RDONLY);  // an existing file (may belong to another user)
      if (fd < 0 && errno == ENOENT) fd = ::open(path.c_str(), O_RDONLY | O_CREAT, 0666);
      if (fd < 0) continue;
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return DomainLease(d, fd);
      ::close(fd);
    }
    return std::nullopt;
  }

  // A lease in the default range; throws (gtest reports the test as failed) when none is free.
  DomainLease() : DomainLease(take()) {}
  DomainLease(DomainLease&& o) noexcept : domain_(o.domain_), fd_(std::exchange(o.fd_, -1)) {}
  DomainLease& operator=(DomainLease&& o) noexcept {
    if (this != &o) {
      release();
      domain_ = o.domain_;
      fd_ = std::exchange(o.fd_, -1);
    }
    return *this;
  }
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;
  // Closing (not LOCK_UN) keeps the lock for spawned programs that still hold the descriptor.
  ~DomainLease() { release(); }

  uint32_t domain() const { return domain_; }

 private:
  DomainLease(uint32_t domain, int fd) : domain_(domain), fd_(fd) {}
  static DomainLease take() {
    auto l = try_acquire();
    if (!l)
      throw std::runtime_error("DomainLease: every DDS test domain " + std::to_string(kFirst) + ".." +
                               std::to_string(kLast) + " is in use (locks " + lock_path(kFirst) + " ...)");
    return std::move(*l);
  }
  void release() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  uint32_t domain_ = 0;
  int fd_ = -1;
};

}  // namespace ldrn::testing
