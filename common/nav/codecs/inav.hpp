#pragma once
// Galileo I/NAV on E1-B (OS SIS ICD 4.3): nominal pages of 2 s = even part + odd part, 250
// symbols each at 250 sps. A page part is 10 sync symbols 0101100000 followed by 240 symbols:
// the 120 bits of the part (114 + 6 zero tail bits) convolutionally encoded (fec.hpp, G2 inverted,
// encoder reset per part) and block interleaved (8 rows x 30 columns: written column-wise with
// 8 symbols per column, read row-wise, i.e. tx[r*30+c] = enc[c*8+r]).
// Even part: even/odd 0, page type 0, word bits 1-112, tail. Odd part: even/odd 1, page type 0,
// word bits 113-128, 40 reserved (OSNMA) bits, 22 SAR bits, 2 spare, CRC-24Q over the 196 bits
// (even part without tail + odd part up to the spare bits), 8 SSP bits, tail.
// Word types (128 bits, Table 40-48): 1-4 ephemeris/clock (IODnav, toe/toc 60 s, 2^-31
// semicircle angles ...), 5 ionosphere/BGD/health/WN/TOW, 0 with time field 10 (WN, TOW), 6 GST-UTC.
// Subframe of 30 s (15 pages) starting at GST multiples of 30 s: word types
// 2, 4, 6, 0, 0, 0, 0, 0, 0, 0, 1, 3, 5, 0, 0 (almanac pages sent as word 0). Page time tags (WN,
// TOW) name the start of the page's even part.
#include <optional>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/nav/codecs/bits.hpp"
#include "common/nav/ephemeris.hpp"

namespace ldrn::nav::codecs {

inline constexpr int kInavPageSymbols = 500;
inline constexpr std::array<int, 15> kInavSubframeWords{2, 4, 6, 0, 0, 0, 0, 0, 0, 0, 1, 3, 5, 0, 0};

struct InavIono {
  double ai0 = 0, ai1 = 0, ai2 = 0;  // NeQuick effective ionisation coefficients
};

// 128-bit word of the given type (0-6) for ephemeris e at page time t_page (GST = GPST).
gnss::Result<Bits> inav_word(const KeplerEph& e, int type, const GpsTime& t_page, const InavIono& iono = {});
// The 500 symbols (0/1, transmission order) of one nominal page carrying word.
Bits inav_page_symbols(const Bits& word128);
// Decodes the 500 soft symbols of a page (sync patterns at symbols 0 and 250), checks the even/odd
// flags and the CRC; returns the 128-bit word.
gnss::Result<Bits> inav_decode_page(const std::vector<float>& soft500);
// Page word type at GST time-of-week tow_s (page start, even).
int inav_word_type_at(int tow_s);

struct InavEphAccumulator {
  std::optional<Bits> w[6];  // words 1..5 (index 1..5)
};
// Ephemeris from word types 1-5 of one IODnav; week from word 5 (GST week, returned as GPS week).
gnss::Result<KeplerEph> inav_ephemeris(const InavEphAccumulator& acc, int prn);

}  // namespace ldrn::nav::codecs
