// Range checks for the isValid(std::string* why) of the settings structs of every library: each
// returns false with "<field> must be <condition> (is <value>)" in *why.
#pragma once

#include <sstream>
#include <string>

namespace rigcal::detail {

class SettingsCheck {
 public:
  explicit SettingsCheck(std::string* why) : why_(why) {}
  /// check(ok, field, condition, value): records the first failure; returns *this for chaining.
  template <typename T>
  SettingsCheck& require(bool ok, const char* field, const char* condition, const T& value) {
    if (!ok && ok_) {
      ok_ = false;
      if (why_) {
        std::ostringstream os;
        os << field << " must be " << condition << " (is " << value << ")";
        *why_ = os.str();
      }
    }
    return *this;
  }
  /// A nested settings struct: its own isValid, its message prefixed by the field name.
  template <typename S>
  SettingsCheck& nested(const S& settings, const char* field) {
    std::string inner;
    if (ok_ && !settings.isValid(&inner)) {
      ok_ = false;
      if (why_) *why_ = std::string(field) + "." + inner;
    }
    return *this;
  }
  /// A rule between fields, or one without a single value: "<field> <what>" in *why.
  SettingsCheck& rule(bool ok, const char* field, const std::string& what) {
    if (!ok && ok_) {
      ok_ = false;
      if (why_) *why_ = std::string(field) + " " + what;
    }
    return *this;
  }
  bool ok() const { return ok_; }

 private:
  std::string* why_;
  bool ok_ = true;
};

}  // namespace rigcal::detail
