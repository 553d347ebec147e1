// DomainLease (proto/tests/domain_lease.hpp): machine-wide exclusive DDS domains for tests.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/dds/harness.hpp"

namespace ldrn::testing {
namespace {

TEST(DomainLease, TwoLeasesInOneProcessDiffer) {
  const DomainLease a;
  const DomainLease b;
  EXPECT_NE(a.domain(), b.domain());
  for (const auto* l : {&a, &b}) {
    EXPECT_GE(l->domain(), DomainLease::kFirst);
    EXPECT_LE(l->domain(), DomainLease::kLast);
  }
  // A held domain is not leased again, even within the same process.
  EXPECT_FALSE(DomainLease::try_acquire(a.domain(), a.domain()));
}

// The tests that check a domain becomes free again lease from private domains above the shared
// range (kLast < 120..125, one pair per test): a concurrent DDS test leasing the lowest free shared
// domain could otherwise take the freed domain between the release and the check.
TEST(DomainLease, ReleasedOnDestructionAndMove) {
  auto a = DomainLease::try_acquire(120, 121);
  ASSERT_TRUE(a);
  const uint32_t d = a->domain();
  DomainLease moved = std::move(*a);
  a.reset();  // the moved-from lease must not release the lock
  EXPECT_FALSE(DomainLease::try_acquire(d, d));
  auto other = DomainLease::try_acquire(120, 121);
  ASSERT_TRUE(other);
  moved = std::move(*other);  // releases d (the new lease is taken first, so it is another domain)
  EXPECT_NE(moved.domain(), d);
  auto again = DomainLease::try_acquire(d, d);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->domain(), d);
}

// A domain leased by another process (a forked child holding its flock until told to exit) is
// skipped, and free again once that process has gone.
TEST(DomainLease, DomainHeldByAnotherProcessIsSkipped) {
  int to_parent[2], to_child[2];
  ASSERT_EQ(::pipe(to_parent), 0);
  ASSERT_EQ(::pipe(to_child), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {  // child: lease, report the domain, hold it until the parent closes its pipe end
    ::close(to_parent[0]);
    ::close(to_child[1]);
    auto l = DomainLease::try_acquire(122, 123);
    const uint32_t d = l ? l->domain() : 0;
    if (::write(to_parent[1], &d, sizeof d) != sizeof d) ::_exit(2);
    char c = 0;
    while (::read(to_child[0], &c, 1) > 0) {
    }
    ::_exit(l ? 0 : 1);
  }
  ::close(to_parent[1]);
  ::close(to_child[0]);
  uint32_t child_domain = 0;
  ASSERT_EQ(::read(to_parent[0], &child_domain, sizeof child_domain), static_cast<ssize_t>(sizeof child_domain));
  ::close(to_parent[0]);
  EXPECT_NE(child_domain, 0u) << "the child got no lease";
  // While the child holds it: that domain cannot be leased, and a lease of the pair picks the other.
  EXPECT_FALSE(DomainLease::try_acquire(child_domain, child_domain));
  {
    const auto mine = DomainLease::try_acquire(122, 123);
    ASSERT_TRUE(mine);
    EXPECT_NE(mine->domain(), child_domain);
  }
  ::close(to_child[1]);  // the child exits; the kernel drops its lock
  int st = 0;
  ASSERT_EQ(::waitpid(pid, &st, 0), pid);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  EXPECT_TRUE(DomainLease::try_acquire(child_domain, child_domain));
}

// A program the test started keeps the domain taken after the lease object is gone (it inherited
// the descriptor), e.g. when a crashed test left it running.
TEST(DomainLease, SpawnedProgramKeepsTheDomain) {
  std::optional<DomainLease> l = DomainLease::try_acquire(124, 125);
  ASSERT_TRUE(l);
  const uint32_t d = l->domain();
  TempDir dir("lease");
  Proc child({"/bin/sleep", "30"}, dir / "sleep.log");
  ASSERT_TRUE(child.running());
  l.reset();
  EXPECT_FALSE(DomainLease::try_acquire(d, d));
  child.signal(SIGKILL);
  child.wait();
  EXPECT_TRUE(DomainLease::try_acquire(d, d));
}

}  // namespace
}  // namespace ldrn::testing
