// Unit tests of the lock table's single-threaded semantics, run on both implementations of the
// CellLockTable interface (the atomic LockGrid and the striped-mutex reference), plus a differential test
// that the two give the same answer to the same seeded sequence of operations.

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>

#include "swarmgrid/lockgrid/lockgrid.hpp"
#include "swarmgrid/testing/seed.hpp"

namespace swarmgrid::lockgrid {
namespace {

TEST(GridShape, IndexAndCellRoundTrip) {
  const GridShape shape(4, 3, 2);
  ASSERT_EQ(shape.cell_count(), 24u);
  for (CellIndex i = 0; i < 24; ++i) EXPECT_EQ(shape.index_of(shape.cell_of(i)), i);
  EXPECT_EQ(shape.index_of({1, 2, 1}), 1u + 4u * (2u + 3u * 1u));
}

TEST(GridShape, OutOfRangeCellIsRefusedWithItsCoordinates) {
  const GridShape shape(4, 3, 2);
  try {
    (void)shape.index_of({4, 0, 0});
    FAIL() << "expected std::out_of_range";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("(4,0,0)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("4x3x2"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)shape.index_of({-1, 0, 0}), std::out_of_range);
  EXPECT_THROW((void)shape.cell_of(24), std::out_of_range);
}

TEST(GridShape, DegenerateOrOversizedZoneIsRefused) {
  EXPECT_THROW(GridShape(0, 1, 1), std::invalid_argument);
  EXPECT_THROW(GridShape(100000, 100000, 1), std::invalid_argument);  // 10^10 cells: no 32-bit index
}

TEST(GridShape, NeighbourStopsAtTheBoundary) {
  const GridShape shape(2, 1, 1);
  EXPECT_EQ(shape.neighbour({0, 0, 0}, kFaceSteps[0]), (Cell{1, 0, 0}));
  EXPECT_FALSE(shape.neighbour({0, 0, 0}, kFaceSteps[1]).has_value());
  EXPECT_FALSE(shape.neighbour({0, 0, 0}, kFaceSteps[2]).has_value());
}

TEST(GridShape, BreadthFirstDistancesAreFaceMovesAroundBlockedCells) {
  const GridShape shape(4, 3, 2);
  std::vector<std::uint8_t> blocked(shape.cell_count(), 0);
  std::vector<std::uint32_t> dist;
  bfs_distances(shape, blocked, {0, 0, 0}, dist);
  for (std::uint32_t i = 0; i < shape.cell_count(); ++i) {  // no obstacle: the Manhattan distance
    const Cell c = shape.cell_of(i);
    EXPECT_EQ(dist[i], static_cast<std::uint32_t>(c.x + c.y + c.z)) << to_string(c);
  }
  // A wall at x = 1 with one gap at (1, 2, 1): (2, 0, 0) is reached through it.
  for (int y = 0; y < 3; ++y) {
    for (int z = 0; z < 2; ++z) blocked[shape.index_of({1, y, z})] = 1;
  }
  blocked[shape.index_of({1, 2, 1})] = 0;
  bfs_distances(shape, blocked, {0, 0, 0}, dist);
  EXPECT_EQ(dist[shape.index_of({2, 0, 0})], 8u);  // to (0,2,1): 3, through the gap to (2,2,1): 5, down: 8
  EXPECT_EQ(dist[shape.index_of({1, 0, 0})], kUnreachable);  // blocked
  blocked[shape.index_of({1, 2, 1})] = 1;
  bfs_distances(shape, blocked, {0, 0, 0}, dist);
  EXPECT_EQ(dist[shape.index_of({3, 2, 1})], kUnreachable);  // walled off
  bfs_distances(shape, blocked, {1, 0, 0}, dist);              // a blocked start reaches nothing
  EXPECT_EQ(dist[shape.index_of({1, 0, 0})], kUnreachable);
  EXPECT_THROW(bfs_distances(shape, blocked, {4, 0, 0}, dist), std::out_of_range);
}

template <class Table>
class LockTableTest : public ::testing::Test {
 protected:
  GridShape shape{3, 2, 2};
  Table table{shape};
};

using Implementations = ::testing::Types<LockGrid, StripedMutexLockGrid>;
TYPED_TEST_SUITE(LockTableTest, Implementations);

TYPED_TEST(LockTableTest, FreshTableIsFree) {
  for (CellIndex c = 0; c < this->shape.cell_count(); ++c) EXPECT_TRUE(this->table.owner(c).is_free());
}

TYPED_TEST(LockTableTest, AcquireFreeCellMakesCallerTheOwner) {
  const auto r = this->table.try_acquire(5, 7);
  EXPECT_TRUE(r.acquired);
  EXPECT_TRUE(this->table.owner(5).is(7));
  EXPECT_EQ(this->table.owner(5).drone_id(), 7u);
}

TYPED_TEST(LockTableTest, AcquireHeldCellFailsAtOnceAndNamesTheHolder) {
  ASSERT_TRUE(this->table.try_acquire(5, 7).acquired);
  const auto r = this->table.try_acquire(5, 8);
  EXPECT_FALSE(r.acquired);
  EXPECT_TRUE(r.holder.is(7));
  EXPECT_TRUE(this->table.owner(5).is(7));  // the failed attempt changed nothing
}

TYPED_TEST(LockTableTest, ReacquiringYourOwnCellFailsAndNamesYou) {
  ASSERT_TRUE(this->table.try_acquire(2, 3).acquired);
  const auto r = this->table.try_acquire(2, 3);
  EXPECT_FALSE(r.acquired);
  EXPECT_TRUE(r.holder.is(3));
}

TYPED_TEST(LockTableTest, ReleaseByTheHolderFreesTheCell) {
  ASSERT_TRUE(this->table.try_acquire(4, 1).acquired);
  EXPECT_EQ(this->table.release(4, 1), ReleaseResult::released);
  EXPECT_TRUE(this->table.owner(4).is_free());
  EXPECT_TRUE(this->table.try_acquire(4, 2).acquired);
}

TYPED_TEST(LockTableTest, ReleaseOfACellYouDoNotHoldIsDetectedAndChangesNothing) {
  ASSERT_TRUE(this->table.try_acquire(4, 1).acquired);
  EXPECT_EQ(this->table.release(4, 2), ReleaseResult::not_held_by_caller);  // another drone's cell
  EXPECT_TRUE(this->table.owner(4).is(1));
  EXPECT_EQ(this->table.release(3, 1), ReleaseResult::not_held_by_caller);  // a free cell
  EXPECT_TRUE(this->table.owner(3).is_free());
  ASSERT_EQ(this->table.release(4, 1), ReleaseResult::released);
  EXPECT_EQ(this->table.release(4, 1), ReleaseResult::not_held_by_caller);  // a double release
}

TYPED_TEST(LockTableTest, DetectedStaticObstacleHoldsItsCellForever) {
  EXPECT_TRUE(this->table.mark_static_obstacle(6).is_free());
  EXPECT_TRUE(this->table.owner(6).is_obstacle());
  const auto r = this->table.try_acquire(6, 0);
  EXPECT_FALSE(r.acquired);
  EXPECT_TRUE(r.holder.is_obstacle());
  EXPECT_EQ(this->table.release(6, 0), ReleaseResult::not_held_by_caller);
  EXPECT_TRUE(this->table.mark_static_obstacle(6).is_obstacle());  // idempotent
  EXPECT_TRUE(this->table.owner(6).is_obstacle());
}

TYPED_TEST(LockTableTest, ObstacleMarkingOnADronesCellChangesNothing) {
  ASSERT_TRUE(this->table.try_acquire(6, 9).acquired);
  EXPECT_TRUE(this->table.mark_static_obstacle(6).is(9));
  EXPECT_TRUE(this->table.owner(6).is(9));
}

TYPED_TEST(LockTableTest, SequentialSwapIsImpossible) {
  // Two drones on adjacent cells, each trying to take the other's: both fail, whatever the order.
  ASSERT_TRUE(this->table.try_acquire(0, 0).acquired);
  ASSERT_TRUE(this->table.try_acquire(1, 1).acquired);
  EXPECT_FALSE(this->table.try_acquire(1, 0).acquired);
  EXPECT_FALSE(this->table.try_acquire(0, 1).acquired);
}

TYPED_TEST(LockTableTest, OutOfRangeCellThrowsNamingTheIndexAndZone) {
  const CellIndex bad = static_cast<CellIndex>(this->shape.cell_count());
  try {
    (void)this->table.try_acquire(bad, 0);
    FAIL() << "expected std::out_of_range";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(bad)), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("3x2x2"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)this->table.release(bad, 0), std::out_of_range);
  EXPECT_THROW((void)this->table.owner(bad), std::out_of_range);
  EXPECT_THROW((void)this->table.mark_static_obstacle(bad), std::out_of_range);
}

TYPED_TEST(LockTableTest, ResetFreesEverythingAndClearDronesKeepsObstacles) {
  ASSERT_TRUE(this->table.try_acquire(0, 0).acquired);
  ASSERT_TRUE(this->table.mark_static_obstacle(1).is_free());
  this->table.clear_drones();
  EXPECT_TRUE(this->table.owner(0).is_free());
  EXPECT_TRUE(this->table.owner(1).is_obstacle());
  this->table.reset();
  EXPECT_TRUE(this->table.owner(1).is_free());
}

// The tallies of the counting overloads are what a walk of every cell finds, after any sequence of
// acquires, releases (held or not) and markings, and the bulk operations (after which the caller zeroes
// what they cleared).
TYPED_TEST(LockTableTest, HeldTalliesAreWhatAWalkOfTheCellsFinds) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  const GridShape zone(13, 11, 7);
  TypeParam grid(zone);
  HeldTally tally;
  std::mt19937_64 rng(seed);
  const auto cells = static_cast<CellIndex>(zone.cell_count());
  for (int step = 0; step < 20000; ++step) {
    const auto cell = static_cast<CellIndex>(rng() % cells);
    const auto drone = static_cast<DroneId>(rng() % 5);
    switch (rng() % 10) {
      case 0: case 1: case 2: case 3: (void)grid.try_acquire(cell, drone, tally); break;
      case 4: case 5: case 6: (void)grid.release(cell, drone, tally); break;
      case 7: (void)grid.mark_static_obstacle(cell, tally); break;
      case 8:
        if (rng() % 500 == 0) {
          grid.clear_drones();
          tally.drone_cells = 0;
        }
        break;
      default:
        if (rng() % 2000 == 0) {
          grid.reset();
          tally = {};
        }
        break;
    }
    if (step % 97 != 0) continue;
    HeldTally walked;
    for (CellIndex i = 0; i < cells; ++i) {
      walked.drone_cells += grid.owner(i).is_drone() ? 1 : 0;
      walked.obstacle_cells += grid.owner(i).is_obstacle() ? 1 : 0;
    }
    ASSERT_EQ(tally.drone_cells, walked.drone_cells) << "step " << step;
    ASSERT_EQ(tally.obstacle_cells, walked.obstacle_cells) << "step " << step;
  }
}

TEST(LockGridMemory, OneFourByteWordPerCell) {
  EXPECT_EQ(LockGrid::bytes_per_cell(), 4u);
  // 10^8 cells therefore take 400 MB (docs/lockgrid.md; bench/bench_lockgrid.cpp allocates and runs one).
  EXPECT_EQ(LockGrid::bytes_per_cell() * 100'000'000ull, 400'000'000ull);
}

TEST(LockTableDifferential, AtomicAndMutexTablesAgreeOnARandomSequence) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  const GridShape shape(4, 4, 2);
  LockGrid atomic_table(shape);
  StripedMutexLockGrid mutex_table(shape, 7);
  std::mt19937_64 rng(seed);
  const auto cells = static_cast<CellIndex>(shape.cell_count());
  for (int step = 0; step < 20000; ++step) {
    const auto cell = static_cast<CellIndex>(rng() % cells);
    const auto drone = static_cast<DroneId>(rng() % 5);
    switch (rng() % 8) {
      case 0:
      case 1:
      case 2: {
        const auto a = atomic_table.try_acquire(cell, drone);
        const auto b = mutex_table.try_acquire(cell, drone);
        ASSERT_EQ(a.acquired, b.acquired) << "step " << step;
        ASSERT_EQ(a.holder, b.holder) << "step " << step;
        break;
      }
      case 3:
      case 4:
      case 5:
        ASSERT_EQ(atomic_table.release(cell, drone), mutex_table.release(cell, drone)) << "step " << step;
        break;
      case 6:
        ASSERT_EQ(atomic_table.mark_static_obstacle(cell), mutex_table.mark_static_obstacle(cell)) << "step " << step;
        break;
      default:
        if (rng() % 64 == 0) {
          atomic_table.clear_drones();
          mutex_table.clear_drones();
        }
        break;
    }
    ASSERT_EQ(atomic_table.owner(cell), mutex_table.owner(cell)) << "step " << step;
  }
}

}  // namespace
}  // namespace swarmgrid::lockgrid
