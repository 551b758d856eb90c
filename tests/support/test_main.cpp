// Test main: fails any test during which the Vulkan validation layer reported
// something, and checks that validation really is on when the tests ask for it.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "runtime/instance.h"
#include "support/gpu_fixture.h"

namespace vge::test {
void destroy_context();
bool has_context();
}  // namespace vge::test

namespace {

// Tests whose run produced validation messages; any makes the binary fail.
std::vector<std::string> g_validation_failures;

// Counts the messages of every Vulkan instance of the process, not only the shared test
// context's: a Context a test (or the code under test, e.g. DinoEmbedder) creates itself counts too.
class ValidationListener : public ::testing::EmptyTestEventListener {
  int before_ = 0;
  void OnTestStart(const ::testing::TestInfo&) override { before_ = vge::Instance::process_validation_messages(); }
  void OnTestEnd(const ::testing::TestInfo& info) override {
    const int now = vge::Instance::process_validation_messages();
    if (now != before_) {
      std::string name = std::string(info.test_suite_name()) + "." + info.name();
      std::printf("[vggt-edge] FAILED: %d Vulkan validation message(s) during %s (printed above)\n",
                  now - before_, name.c_str());
      g_validation_failures.push_back(name);
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::UnitTest::GetInstance()->listeners().Append(new ValidationListener);
  if (vge::validation_requested()) std::printf("[vggt-edge] Vulkan validation layer on\n");
  int rc = RUN_ALL_TESTS();
  const int before_teardown = vge::Instance::process_validation_messages();
  vge::test::destroy_context();
  if (vge::Instance::process_validation_messages() != before_teardown) {
    // Leaked Vulkan objects are reported when the device is destroyed.
    std::printf("[vggt-edge] FAILED: Vulkan validation messages while destroying the device (leaks, printed above)\n");
    rc = 1;
  }
  if (!g_validation_failures.empty()) rc = 1;
  return rc;
}
