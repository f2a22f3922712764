// Regression: GridTracker segfaulted in LogLikelihood (shapetrack run --trackers grid) when the
// library mixed an occupancy_grid.o built before the shared zero tile with a newer
// grid_tracker.o: Grow() then left unwritten table slots null, and the branch-free weighing loop
// dereferences every slot. This pins the invariant the hot loops rely on.
#include <gtest/gtest.h>

#include "shapetrack/tracker/grid/occupancy_grid.h"

namespace st = shapetrack::tracker;

TEST(RegressionSegv, GrownTileTableHasNoNullSlots) {
  st::LogOddsGrid g;
  g.MutableTile(0, 0);
  g.MutableTile(-5, 3);   // grows left and up
  g.MutableTile(4, -6);   // grows right and down (re-centers the table origin)
  ASSERT_EQ(g.tiles_x(), 10);
  ASSERT_EQ(g.tiles_y(), 10);
  const std::size_t n = static_cast<std::size_t>(g.tiles_x()) * g.tiles_y();
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_NE(g.Table()[i].get(), nullptr) << "slot " << i;
  }
  EXPECT_EQ(g.TileAt(1, 1), st::LogOddsGrid::ZeroTile().get());
  EXPECT_EQ(g.Get(20, 20), 0);
  EXPECT_EQ(g.NumTiles(), 3u);
}
