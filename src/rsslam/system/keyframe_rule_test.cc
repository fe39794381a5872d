// The residual keyframe rule (KeyframeSelectionOptions::cost_factor) in a synchronous run: every
// frame past the bootstrap whose tracking cost passed the factor times that of the first frame
// tracked on its keyframe made a new keyframe, and the rule makes keyframes the closeness score
// alone does not.
#include <gtest/gtest.h>

#include <vector>

#include "rsslam/system/system.h"
#include "rsslam/testing/system_sequence.h"

namespace rsslam::system {
namespace {

class FrameLog : public Observer {
 public:
  void OnFrame(const FrameResult& r) override { frames.push_back(r); }
  std::vector<FrameResult> frames;
};

std::vector<FrameResult> RunSync(const testing::TestSequence& seq, float cost_factor) {
  SystemOptions o;
  o.camera = seq.camera;
  o.seed = 1;
  o.keyframes.cost_factor = cost_factor;  // the filter back end: 0 is no residual rule
  FrameLog log;
  System slam(o);
  slam.AddObserver(&log);
  for (size_t k = 0; k < seq.images.size(); ++k) slam.Feed(k, seq.t_s[k], seq.images[k]);
  slam.Finish();
  return log.frames;
}

int Keyframes(const std::vector<FrameResult>& frames) {
  int n = 0;
  for (const FrameResult& r : frames) n += r.new_keyframe;
  return n;
}

TEST(KeyframeRule, AFrameWhoseCostRosePastTheFactorMakesAKeyframe) {
  const testing::TestSequence seq = testing::RenderTestSequence(sim::MotionPreset::kMedium, 60);
  constexpr float kFactor = 1.3f;
  const std::vector<FrameResult> with_rule = RunSync(seq, kFactor);
  const int bootstrap_frames = SystemOptions().bootstrap.frames;
  // Synchronous: a frame that makes a keyframe reports the new one, and was tracked on the
  // keyframe of the frame before it.
  int tracked_on = -1;
  double first = 0;  // cost of the first frame tracked on `tracked_on`
  int checked = 0, rose = 0;
  for (const FrameResult& r : with_rule) {
    ASSERT_TRUE(r.tracked()) << "frame " << r.index;
    if (r.state != FrameState::kTracked) continue;
    if (r.keyframe_id != tracked_on && !r.new_keyframe) {
      tracked_on = r.keyframe_id;
      first = r.final_cost;
    }
    if (r.index <= bootstrap_frames + 1) continue;
    ++checked;
    if (r.final_cost > kFactor * first) {
      ++rose;
      EXPECT_TRUE(r.new_keyframe) << "frame " << r.index << ": cost " << r.final_cost
                                  << " against the keyframe's first " << first;
    }
  }
  EXPECT_GT(checked, 30);
  EXPECT_GT(rose, 0);  // the rule was exercised
  const std::vector<FrameResult> without = RunSync(seq, 0.0f);
  EXPECT_GT(Keyframes(with_rule), Keyframes(without));
}

}  // namespace
}  // namespace rsslam::system
