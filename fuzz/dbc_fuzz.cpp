// Fuzzes the DBC parser: any text either parses into a database whose messages encode and
// decode without faults, or is refused with core::InputError. Nothing else may escape.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "sleipnir/core/error.hpp"
#include "sleipnir/drivers/dbc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sleipnir;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto dbc = drivers::Dbc::parse(text, "fuzz.dbc");
    std::vector<double> values;
    for (const auto& m : dbc.messages()) {
      drivers::CanFrame f;
      f.id = m.id;
      f.extended = m.extended;
      f.dlc = std::uint8_t(m.length);
      for (std::size_t i = 0; i < f.data.size(); ++i) f.data[i] = std::uint8_t(0xA5 ^ (i * 37));
      if (dbc.decode(f, values)) {
        drivers::CanFrame back;
        (void)drivers::Dbc::encode(m, values, back);
      }
    }
  } catch (const core::InputError&) {
  }
  return 0;
}
