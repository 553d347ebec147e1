// Receiver::add_assistance: assistance without an ionosphere model (a rover's network store
// before any arrived) keeps the model the receiver has; one with a model replaces it.
#include <gtest/gtest.h>

#include "common/sdr/receiver/receiver.hpp"

namespace ldrn::sdr {
namespace {

nav::KlobucharCoeffs klobuchar(double a0) {
  nav::KlobucharCoeffs k;
  k.alpha[0] = a0;
  k.beta[0] = 1e5;
  k.valid = true;
  return k;
}

TEST(ReceiverAssistance, AStoreWithoutAnIonosphereModelKeepsTheReceiversOne) {
  auto rx = Receiver::create({BandConfig{}}, ReceiverOptions{});
  ASSERT_TRUE(rx.ok()) << rx.error().message();
  nav::NavStore with;
  with.set_klobuchar(klobuchar(1e-8));
  (*rx)->add_assistance(with);
  ASSERT_TRUE((*rx)->nav().klobuchar().valid);
  const nav::NavStore without;  // no model: valid = false
  (*rx)->add_assistance(without);
  EXPECT_TRUE((*rx)->nav().klobuchar().valid);
  EXPECT_DOUBLE_EQ((*rx)->nav().klobuchar().alpha[0], 1e-8);
  nav::NavStore newer;
  newer.set_klobuchar(klobuchar(2e-8));
  (*rx)->add_assistance(newer);
  EXPECT_DOUBLE_EQ((*rx)->nav().klobuchar().alpha[0], 2e-8);
}

}  // namespace
}  // namespace ldrn::sdr
