// The watchers' motion blur in a whole cell (paper.yaml's robots and her
// walk): a frame drawn only in a window and the metering grid holds the
// whole frame's pixels there, bit for bit, with the blur on (the watchers'
// windowed frames rely on it), with one sample per pixel and 2 x 2.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "perception/image_noise.h"
#include "sim/cell_simulation.h"
#include "tests/test_util.h"
#include "perception/watcher_observer.h"

namespace safecell::sim {
namespace {

TEST(MotionBlurFrames, AWindowHoldsTheWholeFramesBlurredPixels) {
  for (const char* samples : {"1", "2"}) {
    SCOPED_TRACE(samples);
    // A dim cell: 30 ms exposures, so she and the robots all smear; she walks from 6 s on.
    scenario::ScenarioConfig c = scenario::LoadScenario(
        testing::SourcePath("scenarios/paper.yaml"),
        // (a dimmer cell than the one paper.yaml's Z_d was calibrated in: Z_d declared)
        {{"duration", "9.0"}, {"perception.z_d", "~"}, {"perception.sensor.photons_white_per_ms", "500"},
         {"watchers[0].pixel_samples", samples}, {"watchers[1].pixel_samples", samples}});
    c.validation.enabled = false;
    control::NullEventSink events;
    CellSimulation sim(c, c.seed, &events);
    perception::WatcherObserver& w = *sim.watchers();
    long compared = 0, blurred_frames = 0;
    while (sim.time() < 8.5) {
      sim.Evaluate();
      const long tick = std::lround(sim.time() / c.time_step);
      if (sim.time() > 6.5 && tick % 100 == 0) {
        for (int i = 0; i < w.num_cameras(); ++i) {
          perception::RenderedImage whole, part;
          w.RenderView(i, false, 0, &whole);
          const perception::MotionBlurStats blur = w.last_blur(i);
          if (blur.subframes == 0) continue;
          ++blurred_frames;
          // A window over half the blurred footprint, and the grid.
          perception::RenderRegion region;
          region.rect = cv::Rect(blur.footprint.x, blur.footprint.y, blur.footprint.width / 2, blur.footprint.height);
          region.step = perception::ImageNoise::kMeterStep;
          region.offset = perception::ImageNoise::kMeterOffset;
          w.RenderView(i, false, 0, &part, &region);
          EXPECT_EQ(w.last_blur(i).subframes, blur.subframes);
          for (int y = 0; y < whole.bgr.rows; ++y) {
            for (int x = 0; x < whole.bgr.cols; ++x) {
              if (!region.rect.contains(cv::Point(x, y)) && !(region.OnGrid(x) && region.OnGrid(y))) continue;
              ASSERT_EQ(part.bgr.at<cv::Vec3b>(y, x), whole.bgr.at<cv::Vec3b>(y, x))
                  << w.camera(i).config().name << " t = " << sim.time() << " pixel " << x << ", " << y;
              compared += blur.footprint.contains(cv::Point(x, y));
            }
          }
        }
      }
      sim.Advance();
    }
    EXPECT_GE(blurred_frames, 30);     // both cameras, most of the 20 instants
    EXPECT_GT(compared, 100000);       // pixels of blurred footprints compared
  }
}

}  // namespace
}  // namespace safecell::sim
