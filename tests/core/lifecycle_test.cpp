#include "pickcell/core/ports/lifecycle.hpp"

#include <gtest/gtest.h>

#include "pickcell/core/errors.hpp"

namespace pickcell {
namespace {

class CountingComponent : public Component {
 public:
  CountingComponent() : Component("counting") {}
  int configured = 0;
  int activated = 0;
  bool fail_activation = false;

 protected:
  void on_configure() override { ++configured; }
  void on_activate() override {
    if (fail_activation) throw IoError("device did not answer");
    ++activated;
  }
};

TEST(Lifecycle, HappyPathThroughEveryState) {
  CountingComponent c;
  EXPECT_EQ(c.state(), LifecycleState::kUnconfigured);
  c.configure();
  EXPECT_EQ(c.state(), LifecycleState::kInactive);
  c.activate();
  EXPECT_TRUE(c.active());
  c.deactivate();
  EXPECT_EQ(c.state(), LifecycleState::kInactive);
  c.activate();
  EXPECT_EQ(c.configured, 1);
  EXPECT_EQ(c.activated, 2);
}

TEST(Lifecycle, MisuseThrowsAndNamesTheState) {
  CountingComponent c;
  EXPECT_THROW(c.activate(), StateError);
  c.configure();
  EXPECT_THROW(c.configure(), StateError);
  try {
    c.deactivate();
    FAIL();
  } catch (const StateError& e) {
    EXPECT_NE(std::string(e.what()).find("inactive"), std::string::npos);
  }
}

TEST(Lifecycle, FailingActivationEndsInErrorWithTheMessage) {
  CountingComponent c;
  c.fail_activation = true;
  c.configure();
  EXPECT_THROW(c.activate(), IoError);
  EXPECT_EQ(c.state(), LifecycleState::kError);
  EXPECT_EQ(c.status().message, "device did not answer");
  EXPECT_THROW(c.configure(), StateError);
  c.recover();
  EXPECT_EQ(c.state(), LifecycleState::kUnconfigured);
  EXPECT_TRUE(c.status().message.empty());
}

}  // namespace
}  // namespace pickcell
