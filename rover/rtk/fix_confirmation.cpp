#include "rover/rtk/fix_confirmation.hpp"

namespace ldrn::rtk {

bool FixConfirmation::take_carried(const gnss::GpsTime& t, bool epoch_fixed, const gnss::Vec3& r_epoch,
                                   bool carried_fixed, const gnss::Vec3& r_carried) {
  if (!carried_fixed) {
    confirmed_at_.reset();
    agreeing_ = 0;
  } else if (epoch_fixed) {
    if ((r_epoch - r_carried).norm() <= o_.tolerance_m) {
      ++agreeing_;
      confirmed_at_ = t;
      strength_ = agreeing_;
    } else {
      confirmed_at_.reset();
      agreeing_ = 0;
    }
  } else {
    agreeing_ = 0;
  }
  if (epoch_fixed || !carried_fixed || !confirmed_at_) return false;
  const double window = strength_ >= 2 ? o_.window_s : o_.window_single_s;
  return t - *confirmed_at_ <= window + 1e-6;
}

}  // namespace ldrn::rtk
