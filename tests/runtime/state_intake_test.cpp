#include "runtime/state_intake.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

namespace pma::runtime {
namespace {

/// A source as a node makes one: 12 bytes of a GUID prefix, here all n.
SourceId source(std::uint8_t n) {
  SourceId id;
  std::fill(id.bytes.begin(), id.bytes.begin() + 12, n);
  id.size = 12;
  return id;
}

const SourceId kPlant = source(0xa1);
const SourceId kRogue = source(0x0b);

TEST(StateIntake, AcceptsOnlyTheRunsPlantAndCountsTheRestByKind) {
  StateIntake intake(2);
  intake.know_plant(kPlant);
  intake.know_plant(kRogue);  // the first plant stays
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(intake.admit(0, std::vector<double>{1.0, 2.0}, kPlant).verdict, StateVerdict::accepted);
  const StateAdmission rogue = intake.admit(1, std::vector<double>{1.0, 2.0}, kRogue);
  EXPECT_EQ(rogue.verdict, StateVerdict::rejected);
  EXPECT_TRUE(rogue.first_of_kind);
  EXPECT_EQ(rogue.reason,
            "state 1 rejected: written by participant 0b0b0b0b0b0b0b0b0b0b0b0b, not by the run's plant "
            "a1a1a1a1a1a1a1a1a1a1a1a1");
  EXPECT_FALSE(intake.admit(1, std::vector<double>{3.0, 4.0}, kRogue).first_of_kind);  // counted only
  // The values are checked before the writer: a bad sample of the plant's counts as what it is.
  const StateAdmission not_finite = intake.admit(1, std::vector<double>{nan, 0.0}, kPlant);
  EXPECT_EQ(not_finite.reason, "state 1 rejected: state xi[0] is not finite (nan)");
  EXPECT_TRUE(not_finite.first_of_kind);
  EXPECT_EQ(intake.admit(1, std::vector<double>{0.0, -inf}, kRogue).verdict, StateVerdict::rejected);
  const StateAdmission wrong = intake.admit(1, std::vector<double>{1.0, 2.0, 3.0}, kRogue);
  EXPECT_EQ(wrong.reason, "state 1 rejected: state xi has dimension 3, expected 2");
  EXPECT_TRUE(intake.count_unknown_run());
  EXPECT_FALSE(intake.count_unknown_run());
  EXPECT_EQ(intake.count_refused_gains(), 1u);
  EXPECT_EQ(intake.count_refused_gains(), 2u);
  EXPECT_EQ(
      intake.rejected(),
      (RejectedStates{.not_finite = 2, .wrong_dimension = 1, .not_from_plant = 2, .overflow = 0, .unknown_run = 2}));
  EXPECT_EQ(intake.rejected().total(), 7u);
  EXPECT_EQ(intake.record(),
            "rejected states 7 (not_finite 2, wrong_dimension 1, not_from_plant 2, overflow 0, unknown_run 2); "
            "refused gains 2");
}

// The plant's first state may come before its answer to the claim: valid states are held, and once the plant is
// known, its own are handed over in arrival order and the others rejected.
TEST(StateIntake, HoldsStatesUntilThePlantIsKnown) {
  StateIntake intake(1);
  std::vector<std::string> first;
  EXPECT_TRUE(intake.take_held(first).empty());  // no plant yet: nothing handed over
  EXPECT_EQ(intake.admit(0, std::vector<double>{5.0}, kRogue).verdict, StateVerdict::held);
  EXPECT_EQ(intake.admit(0, std::vector<double>{1.0}, kPlant).verdict, StateVerdict::held);
  EXPECT_EQ(intake.admit(1, std::vector<double>{6.0}, kRogue).verdict, StateVerdict::held);
  EXPECT_EQ(intake.admit(1, std::vector<double>{std::numeric_limits<double>::quiet_NaN()}, kPlant).verdict,
            StateVerdict::rejected);  // bad values are rejected at once
  intake.know_plant(kPlant);
  const std::vector<HeldState> held = intake.take_held(first);
  ASSERT_EQ(held.size(), 1u);
  EXPECT_EQ(held[0].step, 0);
  EXPECT_EQ(held[0].xi, (std::vector<double>{1.0}));
  ASSERT_EQ(first.size(), 1u);  // the first rejection of its kind, to be logged
  EXPECT_EQ(first[0],
            "state 0 rejected: written by participant 0b0b0b0b0b0b0b0b0b0b0b0b, not by the run's plant "
            "a1a1a1a1a1a1a1a1a1a1a1a1");
  EXPECT_EQ(intake.rejected().not_from_plant, 2u);
  EXPECT_EQ(intake.rejected().not_finite, 1u);
  EXPECT_TRUE(intake.take_held(first).empty());  // handed over once
}

TEST(StateIntake, HoldsAtMostKMaxHeldStates) {
  StateIntake intake(1);
  for (std::size_t i = 0; i < StateIntake::kMaxHeld; ++i) {
    ASSERT_EQ(intake.admit(static_cast<std::int64_t>(i), std::vector<double>{0.0}, kRogue).verdict, StateVerdict::held);
  }
  const StateAdmission over = intake.admit(9999, std::vector<double>{0.0}, kPlant);
  EXPECT_EQ(over.verdict, StateVerdict::rejected);
  EXPECT_EQ(over.reason, "state 9999 rejected: 4096 states already wait for the plant's answer to the claim");
  EXPECT_EQ(intake.rejected().overflow, 1u);
  EXPECT_THROW(StateIntake(0), std::invalid_argument);
}

}  // namespace
}  // namespace pma::runtime
