#include "skyrelay/common/isolate.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <stdexcept>
#include <thread>

namespace {

using namespace std::chrono_literals;
using skyrelay::IsolatedStatus;
using skyrelay::run_isolated;

TEST(RunIsolated, WorkThatReturnsOrThrowsCompletesInAChildAndLeavesTheParentAsItWas) {
  int touched = 0;
  EXPECT_EQ(run_isolated([&] { touched = 1; }, 10s).status, IsolatedStatus::completed);
  EXPECT_EQ(touched, 0) << "the work ran in a child's copy of memory";
  const auto thrown = run_isolated([] { throw std::runtime_error("refused"); }, 10s);
  EXPECT_EQ(thrown.status, IsolatedStatus::completed) << "an exception is survivable";
}

TEST(RunIsolated, ACrashInTheChildIsReportedWithItsSignal) {
  const auto out = run_isolated([] { std::raise(SIGSEGV); }, 10s);
  ASSERT_EQ(out.status, IsolatedStatus::crashed);
  // AddressSanitizer catches the SEGV itself: it then exits with status 1, or aborts
  // (SIGABRT) where ASAN_OPTIONS has abort_on_error=1, as the asan test preset does.
  EXPECT_TRUE(out.signal == SIGSEGV || out.signal == SIGABRT || out.exit_status != 0)
      << out.description;
  const auto aborted = run_isolated([] { std::abort(); }, 10s);
  ASSERT_EQ(aborted.status, IsolatedStatus::crashed);
  EXPECT_TRUE(aborted.signal == SIGABRT || aborted.exit_status != 0) << aborted.description;
}

TEST(RunIsolated, AnAbnormalExitIsACrash) {
  const auto out = run_isolated([] { std::_Exit(7); }, 10s);
  EXPECT_EQ(out.status, IsolatedStatus::crashed);
  EXPECT_EQ(out.exit_status, 7);
  EXPECT_EQ(out.description, "exit status 7");
}

TEST(RunIsolated, WorkThatNeverEndsIsKilledAtTheTimeout) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto out = run_isolated(
      [] {
        for (;;) std::this_thread::sleep_for(1s);
      },
      200ms);
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(out.status, IsolatedStatus::timed_out);
  EXPECT_GE(waited, 200ms);
  EXPECT_LT(waited, 5s) << "the child was killed, not waited for";
}

}  // namespace
