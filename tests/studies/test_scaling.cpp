// Unit tests of the equivalent-system generator (thesis ch. 5, docs/scaling.md). Every expected
// value is computed here from the scaling laws; diameters are mostly powers of two, for which the
// laws are exact in floating point.
#include "gw/studies/scaling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "gw/common/error.hpp"

namespace sc = gw::studies::scaling;

namespace {

// The thesis' 2D thermal-wall column (ch. 6: N = 60, l_x = 5 d, F = 12) with r = 0.9.
sc::System column2d_thermal() {
  sc::System s;
  s.dimension = 2;
  s.N = 60;
  s.N_exact = 60;
  s.lx = 5.0;
  s.r = 0.9;
  s.container = sc::Container::column;
  s.drive = sc::Drive::thermal_wall;
  s.T0 = 15.0;
  s.v_min = 1e-5;
  return s;
}

// The thesis' 3D vibrated column (sec. 5.4: l_x = l_y = 5, F = 12, w_f = 30, A_f = 0.1).
sc::System column3d_vibrated() {
  sc::System s;
  s.dimension = 3;
  s.N = 300;
  s.N_exact = 300;
  s.lx = 5.0;
  s.ly = 5.0;
  s.r = 0.9;
  s.container = sc::Container::column;
  s.drive = sc::Drive::vibration;
  s.w_f = 30.0;
  s.A_f = 0.1;
  s.v_min = 1e-10;
  return s;
}

// The thesis' 3D wide box (sec. 5.4: l_x = 50 fixed, l_y = 5, F = 12).
sc::System wide3d_vibrated() {
  sc::System s = column3d_vibrated();
  s.container = sc::Container::wide;
  s.lx = 50.0;
  s.N = 3000;
  s.N_exact = 3000;
  return s;
}

// A 2D wide box: l_x fixed, N ~ d^-2.
sc::System wide2d_vibrated() {
  sc::System s;
  s.dimension = 2;
  s.N = 600;
  s.N_exact = 600;
  s.lx = 50.0;
  s.r = 0.99;
  s.container = sc::Container::wide;
  s.drive = sc::Drive::vibration;
  s.w_f = 20.0;
  s.A_f = 0.1;
  s.v_min = 1e-10;
  return s;
}

std::string g10(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

// Runs f, expects gw::InputError, returns its message.
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const gw::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no gw::InputError thrown";
  return {};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

const double kDyadic[] = {2.0, 1.0, 0.5, 0.25, 0.125, 0.0625};

}  // namespace

TEST(ScalingLaws, Column2dThermalWall) {
  const sc::System ref = column2d_thermal();
  const double eps1 = (1.0 - ref.r) * (1.0 + ref.r);
  for (const double d : kDyadic) {
    const sc::System s = sc::rescale(ref, d);
    SCOPED_TRACE("d = " + g10(d));
    EXPECT_EQ(s.d, d);
    EXPECT_EQ(s.dimension, 2);
    EXPECT_NEAR(sc::eps(s), d * d * eps1, 1e-15 * d * d * eps1 + 2e-16);  // (5.24)
    EXPECT_DOUBLE_EQ(s.r, std::sqrt(1.0 - d * d * eps1));
    EXPECT_EQ(sc::effective_dimension(s), 1);
    EXPECT_EQ(s.N, static_cast<std::int64_t>(60.0 / d));  // (5.33), D_e = 1: exact for these d
    EXPECT_DOUBLE_EQ(s.N_exact, 60.0 / d);
    EXPECT_DOUBLE_EQ(s.lx, 5.0 * d);  // base follows d
    EXPECT_EQ(s.ly, 0.0);
    EXPECT_EQ(s.T0, 15.0);                            // k_B T0 / m invariant
    EXPECT_DOUBLE_EQ(sc::mass(s) * s.T0, d * d * 15.0);  // [k_B T0]_d = d^2 (5.6)
    EXPECT_DOUBLE_EQ(s.v_min, 1e-5 * std::sqrt(d));   // sec. 5.4: 10^-5 sqrt(g d)
    EXPECT_DOUBLE_EQ(sc::mass(s), d * d);
    EXPECT_TRUE(s.notes.empty());
  }
}

TEST(ScalingLaws, Column3dVibrated) {
  const sc::System ref = column3d_vibrated();
  const double eps1 = (1.0 - ref.r) * (1.0 + ref.r);
  for (const double d : kDyadic) {
    const sc::System s = sc::rescale(ref, d);
    SCOPED_TRACE("d = " + g10(d));
    EXPECT_DOUBLE_EQ(s.r, std::sqrt(1.0 - d * d * eps1));
    EXPECT_EQ(s.N, static_cast<std::int64_t>(300.0 / d));  // [N]_d = d^-1 (sec. 5.4)
    EXPECT_DOUBLE_EQ(s.lx, 5.0 * d);
    EXPECT_DOUBLE_EQ(s.ly, 5.0 * d);
    EXPECT_DOUBLE_EQ(s.A_f, 0.1 * d);               // A_f = 0.1 d
    EXPECT_DOUBLE_EQ(s.w_f, 30.0 / std::sqrt(d));   // (5.31)
    EXPECT_DOUBLE_EQ(s.v_min, 1e-10 * std::sqrt(d));
    EXPECT_DOUBLE_EQ(sc::mass(s), d * d * d);
  }
  // The thesis' numbers: N = 1200 at d = 1/4 (sec. 5.4, column).
  EXPECT_EQ(sc::rescale(ref, 0.25).N, 1200);
}

TEST(ScalingLaws, Wide3dKeepsLxAndScalesLy) {
  const sc::System ref = wide3d_vibrated();
  EXPECT_EQ(sc::effective_dimension(ref), 2);
  for (const double d : kDyadic) {
    const sc::System s = sc::rescale(ref, d);
    SCOPED_TRACE("d = " + g10(d));
    EXPECT_EQ(s.lx, 50.0);
    EXPECT_DOUBLE_EQ(s.ly, 5.0 * d);
    EXPECT_DOUBLE_EQ(s.N_exact, 3000.0 / (d * d));  // N_d = N_1 (d_1/d)^2 (sec. 5.4, wide)
  }
  // The thesis' "N_1/16 ~ 8 x 10^5" for the wide box.
  EXPECT_EQ(sc::rescale(ref, 0.0625).N, 768000);
}

TEST(ScalingLaws, Wide2dKeepsLx) {
  const sc::System ref = wide2d_vibrated();
  for (const double d : kDyadic) {
    const sc::System s = sc::rescale(ref, d);
    SCOPED_TRACE("d = " + g10(d));
    EXPECT_EQ(s.lx, 50.0);
    EXPECT_EQ(s.ly, 0.0);
    EXPECT_DOUBLE_EQ(s.N_exact, 600.0 / (d * d));
    EXPECT_DOUBLE_EQ(s.w_f, 20.0 / std::sqrt(d));
    EXPECT_DOUBLE_EQ(s.A_f, 0.1 * d);
  }
}

TEST(ScalingLaws, NonDyadicDiameter) {
  const sc::System ref = column3d_vibrated();
  const double d = 0.3;
  const sc::System s = sc::rescale(ref, d);
  EXPECT_EQ(s.N, 1000);  // 300 / 0.3, an integer up to the last bit: no note
  EXPECT_TRUE(s.notes.empty());
  EXPECT_NEAR(sc::eps(s) / (d * d * sc::eps(ref)), 1.0, 1e-13);
  EXPECT_NEAR(s.w_f * std::sqrt(d), 30.0, 1e-13);
  EXPECT_NEAR(s.A_f / d, 0.1, 1e-15);
}

TEST(ScalingLaws, ReferenceItselfIsUnchanged) {
  for (const sc::System& ref : {column2d_thermal(), column3d_vibrated(), wide3d_vibrated(), wide2d_vibrated()}) {
    const sc::System s = sc::rescale(ref, ref.d);
    EXPECT_EQ(s.r, ref.r);
    EXPECT_EQ(s.N, ref.N);
    EXPECT_EQ(s.lx, ref.lx);
    EXPECT_EQ(s.ly, ref.ly);
    EXPECT_EQ(s.w_f, ref.w_f);
    EXPECT_EQ(s.A_f, ref.A_f);
    EXPECT_EQ(s.T0, ref.T0);
    EXPECT_EQ(s.v_min, ref.v_min);
  }
}

TEST(ScalingInvariants, ShakingStrengthAccelerationAndFilling) {
  for (const sc::System& ref : {column3d_vibrated(), wide3d_vibrated(), wide2d_vibrated(), column2d_thermal()}) {
    const double S1 = sc::shaking_strength(ref);
    const double G1 = sc::peak_acceleration(ref);
    const double F1 = sc::filling(ref);
    for (const double d : kDyadic) {
      const sc::System s = sc::rescale(ref, d);
      SCOPED_TRACE(sc::to_string(ref.container) + " " + std::to_string(ref.dimension) + "D, d = " + g10(d));
      EXPECT_NEAR(sc::shaking_strength(s), S1, 1e-14 * S1);  // (5.35)
      EXPECT_NEAR(sc::peak_acceleration(s), G1, 1e-14 * G1);
      EXPECT_DOUBLE_EQ(sc::filling(s), F1 / d);  // (5.34): [F]_d = d^-1, F d invariant
    }
  }
  // The thesis' reference values: F_1 = 12 in all its systems, S = A^2 w^2 / (g d) = 9.
  EXPECT_DOUBLE_EQ(sc::filling(column2d_thermal()), 12.0);
  EXPECT_DOUBLE_EQ(sc::filling(column3d_vibrated()), 12.0);
  EXPECT_DOUBLE_EQ(sc::filling(wide3d_vibrated()), 12.0);
  EXPECT_DOUBLE_EQ(sc::shaking_strength(column3d_vibrated()), 0.01 * 900.0);
  EXPECT_EQ(sc::shaking_strength(column2d_thermal()), 0.0);
}

TEST(ScalingRoundTrip, DownAndBackRestoresTheReference) {
  for (const sc::System& ref : {column2d_thermal(), column3d_vibrated(), wide3d_vibrated(), wide2d_vibrated()}) {
    for (const double d : {2.0, 0.5, 0.25, 0.0625, 0.3, 0.7}) {
      SCOPED_TRACE(sc::to_string(ref.container) + " " + std::to_string(ref.dimension) + "D, d = " + g10(d));
      const sc::System sd = sc::rescale(ref, d);
      // Re-scale S_d by 1/d relative to itself.
      const sc::System back = sc::rescale(sd, sd.d * (1.0 / d));
      EXPECT_DOUBLE_EQ(back.d, 1.0);
      EXPECT_EQ(back.N, ref.N);
      EXPECT_DOUBLE_EQ(back.lx, ref.lx);
      EXPECT_DOUBLE_EQ(back.ly, ref.ly);
      EXPECT_DOUBLE_EQ(back.A_f, ref.A_f);
      EXPECT_DOUBLE_EQ(back.w_f, ref.w_f);
      EXPECT_DOUBLE_EQ(back.T0, ref.T0);
      EXPECT_DOUBLE_EQ(back.v_min, ref.v_min);
      // r_d is stored to half an ulp (~1e-16); going back multiplies 1 - r^2 by 1/d^2, so the
      // error in r_1 grows to ~1e-16 / d^2.
      EXPECT_NEAR(back.r, ref.r, 4e-16 / (d * d));
    }
  }
}

TEST(ScalingRoundTrip, EquivalentSystemsOfAFamilyMember) {
  // Any member can serve as reference: S_1 -> S_1/2 -> S_1/8 equals S_1 -> S_1/8.
  const sc::System ref = wide3d_vibrated();
  const auto family = sc::equivalent_systems(ref, {1.0, 0.5, 0.125});
  ASSERT_EQ(family.size(), 3u);
  const auto from_half = sc::equivalent_systems(family[1], {0.125});
  ASSERT_EQ(from_half.size(), 1u);
  EXPECT_EQ(from_half[0].N, family[2].N);
  EXPECT_DOUBLE_EQ(from_half[0].ly, family[2].ly);
  EXPECT_DOUBLE_EQ(from_half[0].w_f, family[2].w_f);
  EXPECT_DOUBLE_EQ(from_half[0].A_f, family[2].A_f);
  EXPECT_NEAR(from_half[0].r, family[2].r, 1e-15);
}

TEST(ScalingRejects, DiameterBeyondTheRestitutionBound) {
  const sc::System ref = column3d_vibrated();  // r_1 = 0.9: bound (1 - 0.81)^(-1/2) = 2.294
  const double bound = 1.0 / std::sqrt((1.0 - 0.9) * (1.0 + 0.9));
  EXPECT_DOUBLE_EQ(sc::max_diameter(ref), bound);
  const std::string msg = input_error([&] { sc::rescale(ref, 2.3); });
  EXPECT_TRUE(contains(msg, "d = 2.3 ")) << msg;
  EXPECT_TRUE(contains(msg, "r_1 = 0.9 ")) << msg;
  EXPECT_TRUE(contains(msg, "= " + g10(bound))) << msg;
  EXPECT_TRUE(contains(msg, "(5.24)")) << msg;
  // Just below the bound r is real and small.
  const sc::System s = sc::rescale(ref, 2.29);
  EXPECT_GT(s.r, 0.0);
  EXPECT_LT(s.r, 0.07);
  // Near the bound 1 - d^2 eps cancels: the last-bit difference between 0.19 and (1 - r)(1 + r)
  // is amplified by 1/r^2 ~ 300, hence the relative tolerance.
  EXPECT_NEAR(s.r, std::sqrt(1.0 - 2.29 * 2.29 * 0.19), 1e-12 * s.r);
  // equivalent_systems rejects the whole list when one member is invalid.
  EXPECT_THROW(sc::equivalent_systems(ref, {1.0, 0.5, 3.0}), gw::InputError);
}

TEST(ScalingRejects, ElasticReferenceHasNoBound) {
  sc::System ref = column3d_vibrated();
  ref.r = 1.0;
  ref.N = 30000;
  EXPECT_TRUE(std::isinf(sc::max_diameter(ref)));
  const sc::System s = sc::rescale(ref, 100.0);
  EXPECT_EQ(s.r, 1.0);
  EXPECT_EQ(s.N, 300);
}

TEST(ScalingRejects, NonPositiveAndNonFiniteDiameters) {
  const sc::System ref = column2d_thermal();
  for (const double d : {0.0, -0.5, std::nan(""), std::numeric_limits<double>::infinity()}) {
    const std::string msg = input_error([&] { sc::rescale(ref, d); });
    EXPECT_TRUE(contains(msg, "is not a valid diameter")) << msg;
  }
  EXPECT_TRUE(contains(input_error([&] { sc::rescale(ref, -0.5); }), "d = -0.5 "));
}

TEST(ScalingRejects, ParticleNumberRoundingToZero) {
  sc::System ref = wide2d_vibrated();
  ref.r = 0.9;
  ref.N = 1;
  // N = 1 x (1/2)^2 = 0.25 rounds to zero.
  const std::string msg = input_error([&] { sc::rescale(ref, 2.0); });
  EXPECT_TRUE(contains(msg, "d = 2 ")) << msg;
  EXPECT_TRUE(contains(msg, "0.25 ")) << msg;
  EXPECT_TRUE(contains(msg, "rounds to 0")) << msg;
  // 0.5625 rounds to 1 (with a note).
  const sc::System s = sc::rescale(ref, 4.0 / 3.0);
  EXPECT_EQ(s.N, 1);
  EXPECT_EQ(s.notes.size(), 1u);
}

TEST(ScalingRejects, TooManyParticles) {
  const std::string msg = input_error([&] { sc::rescale(wide3d_vibrated(), 1e-7); });
  EXPECT_TRUE(contains(msg, "too many particles")) << msg;
}

TEST(ScalingRejects, InvalidReference) {
  const auto expect_bad = [](sc::System s, const std::string& part) {
    const std::string msg = input_error([&] { sc::rescale(s, 0.5); });
    EXPECT_TRUE(contains(msg, part)) << msg;
  };
  sc::System s = column3d_vibrated();
  s.r = 1.1;
  expect_bad(s, "r = 1.1");
  s = column3d_vibrated();
  s.dimension = 4;
  expect_bad(s, "dimension = 4");
  s = column3d_vibrated();
  s.ly = 0.0;
  expect_bad(s, "l_y = 0");
  s = column2d_thermal();
  s.ly = 3.0;
  expect_bad(s, "l_y = 3");
  s = column2d_thermal();
  s.T0 = 0.0;
  expect_bad(s, "T0 = 0");
  s = column3d_vibrated();
  s.w_f = -1.0;
  expect_bad(s, "w_f = -1");
  s = column3d_vibrated();
  s.N = 0;
  expect_bad(s, "N = 0");
}

TEST(ScalingRounding, NonIntegerParticleNumberIsRoundedWithANote) {
  const sc::System ref = column2d_thermal();
  const double d = 0.7;
  const double exact = 60.0 / d;  // 85.714...
  const sc::System s = sc::rescale(ref, d);
  EXPECT_EQ(s.N, 86);
  EXPECT_DOUBLE_EQ(s.N_exact, exact);
  ASSERT_EQ(s.notes.size(), 1u);
  const std::string& note = s.notes[0];
  char change[32];
  std::snprintf(change, sizeof change, "%+.2e", (86.0 - exact) / exact);
  EXPECT_TRUE(contains(note, "N = 86")) << note;
  EXPECT_TRUE(contains(note, "nearest")) << note;
  EXPECT_TRUE(contains(note, g10(exact))) << note;
  EXPECT_TRUE(contains(note, std::string("F (and the bed mass) by ") + change)) << note;
  EXPECT_EQ(std::string(change), "+3.33e-03");
  // The filling moves by exactly that relative change.
  EXPECT_NEAR(sc::filling(s) * d / sc::filling(ref) - 1.0, (86.0 - exact) / exact, 1e-14);
  // Rounding down gives a negative change.
  const sc::System down = sc::rescale(ref, 0.35);  // 171.43 -> 171
  EXPECT_EQ(down.N, 171);
  ASSERT_EQ(down.notes.size(), 1u);
  EXPECT_TRUE(contains(down.notes[0], "by -2.50e-03")) << down.notes[0];
}

TEST(ScalingRounding, NotesAreNotInherited) {
  sc::System ref = column2d_thermal();
  ref.notes = {"something about the reference"};
  EXPECT_TRUE(sc::rescale(ref, 0.5).notes.empty());
}

TEST(ParseDList, ValidLists) {
  EXPECT_EQ(sc::parse_d_list("1,1/2,1/4,0.125"), (std::vector<double>{1.0, 0.5, 0.25, 0.125}));
  EXPECT_EQ(sc::parse_d_list(" 1 , 1 / 8 ,2e-1,+0.5 "), (std::vector<double>{1.0, 0.125, 0.2, 0.5}));
  EXPECT_EQ(sc::parse_d_list("1/3"), (std::vector<double>{1.0 / 3.0}));
  EXPECT_EQ(sc::parse_d_list("3/16,2"), (std::vector<double>{3.0 / 16.0, 2.0}));
}

TEST(ParseDList, InvalidLists) {
  const auto expect_bad = [](const std::string& list, const std::string& part) {
    const std::string msg = input_error([&] { sc::parse_d_list(list); });
    EXPECT_TRUE(contains(msg, part)) << "list '" << list << "': " << msg;
    EXPECT_TRUE(contains(msg, "\"" + list + "\"")) << msg;
  };
  expect_bad("", "is empty");
  expect_bad("  ", "is empty");
  expect_bad("1,,2", "item 2 is empty");
  expect_bad("1,1/2,", "item 3 is empty");
  expect_bad("1,x", "item 2 'x' is not a number");
  expect_bad("1 2", "item 1 '1 2' is not a number");
  expect_bad("0.5.1", "item 1 '0.5.1' is not a number");
  expect_bad("1/0", "item 1 '1/0' divides by zero");
  expect_bad("1/x", "item 1 '1/x' is not a fraction");
  expect_bad("1/2/3", "item 1 '1/2/3' is not a fraction");
  expect_bad("/2", "item 1 '/2' is not a fraction");
  expect_bad("0", "item 1 '0' = 0 is not a positive");
  expect_bad("1,-1/2", "item 2 '-1/2' = -0.5 is not a positive");
  expect_bad("inf", "item 1 'inf' = inf is not a positive, finite");
  expect_bad("1,0.5,1/2", "item 3 '1/2' repeats item 2 '0.5'");
}

TEST(ScalingCost, EventsAndCostRelativeToTheReference) {
  const sc::System ref = column3d_vibrated();
  const sc::System s = sc::rescale(ref, 0.25);
  EXPECT_DOUBLE_EQ(sc::relative_events(s, ref), (1200.0 / 300.0) * 4.0);
  EXPECT_DOUBLE_EQ(sc::relative_cost(s, ref), 16.0 * std::log2(1200.0) / std::log2(300.0));
  EXPECT_DOUBLE_EQ(sc::relative_events(ref, ref), 1.0);
  const sc::System w = wide3d_vibrated();
  EXPECT_DOUBLE_EQ(sc::relative_events(sc::rescale(w, 0.0625), w), 256.0 * 16.0);
}

TEST(ScalingTable, OneRowPerSystemWithEveryParameterAndTheNotes) {
  const sc::System ref = column3d_vibrated();
  const auto family = sc::equivalent_systems(ref, sc::parse_d_list("1,1/2,1/4,0.7"));
  const std::string table = sc::format_table(ref, family);
  for (const char* col : {"d", "N", "l_x", "l_y", "r", "1-r^2", "w_f", "A_f", "S", "Gamma", "v_min", "F", "F d",
                          "events", "cost"})
    EXPECT_TRUE(contains(table, col)) << col;
  EXPECT_TRUE(contains(table, "3D column, D_e = 1, drive vibration")) << table;
  EXPECT_TRUE(contains(table, "largest valid d = 2.29416")) << table;
  // Header lines (4), column header, 4 rows, 1 note (N = 300/0.7 = 428.57 rounds).
  std::size_t lines = 0;
  for (const char c : table) lines += c == '\n';
  EXPECT_EQ(lines, 4u + 1u + 4u + 1u) << table;
  EXPECT_TRUE(contains(table, "note: d = 0.7: ")) << table;
  EXPECT_TRUE(contains(table, " 1200 ")) << table;      // N at d = 1/4
  EXPECT_TRUE(contains(table, " 42.4264 ")) << table;   // w_f = 30 / sqrt(1/2)
  EXPECT_TRUE(contains(table, " 0.9940447676 ")) << table;  // r = sqrt(1 - 0.19/16) at d = 1/4
  // Thermal wall: T0 columns instead of the vibration ones.
  const sc::System th = column2d_thermal();
  const std::string t2 = sc::format_table(th, sc::equivalent_systems(th, {1.0, 0.5}));
  EXPECT_TRUE(contains(t2, "T0/m")) << t2;
  EXPECT_TRUE(contains(t2, "k_B T0")) << t2;
  EXPECT_FALSE(contains(t2, "w_f")) << t2;
  EXPECT_FALSE(contains(t2, "l_y")) << t2;
  EXPECT_TRUE(contains(t2, " 3.75 ")) << t2;  // k_B T0 = d^2 x 15 at d = 1/2
}
