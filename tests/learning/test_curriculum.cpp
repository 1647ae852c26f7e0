// The curriculum's lesson changes, with ML-Agents' semantics: lesson i's criteria gate the move
// to i + 1, the reward mean is over the last min_lesson_length episodes of the current lesson.
#include <gtest/gtest.h>

#include "foos/learning/curriculum.h"

namespace foos::learning {
namespace {

Lesson lesson(const std::string& name, int value, const std::string& measure, double threshold,
              int min_length, bool smoothing = false) {
  Lesson l;
  l.name = name;
  l.value = value;
  l.measure = measure;
  l.threshold = threshold;
  l.min_lesson_length = min_length;
  l.signal_smoothing = smoothing;
  return l;
}

TEST(Curriculum, NoLessonsNeverMoves) {
  Curriculum c({}, 1000);
  EXPECT_TRUE(c.empty());
  EXPECT_EQ(c.value(3), 3);  // the fallback: foos.lesson
  for (int i = 0; i < 10; ++i) c.add_episode(100);
  EXPECT_FALSE(c.update(999));
  EXPECT_EQ(c.index(), 0);
}

TEST(Curriculum, RewardGateNeedsMinLessonLengthEpisodesAboveTheThreshold) {
  Curriculum c({lesson("a", 0, "reward", 5.0, 4), lesson("b", 1, "reward", 8.0, 2),
                lesson("c", 2, "reward", 0, 1)},
               1000);
  EXPECT_EQ(c.value(), 0);
  for (int i = 0; i < 3; ++i) c.add_episode(10);
  EXPECT_FALSE(c.update(100)) << "3 episodes of the 4 needed";
  c.add_episode(10);
  EXPECT_TRUE(c.update(100));
  EXPECT_EQ(c.index(), 1);
  EXPECT_EQ(c.value(), 1);
  EXPECT_EQ(c.lesson().name, "b");
  EXPECT_EQ(c.episodes_in_lesson(), 0) << "the window empties at a change";
  // The mean is over the last 2 episodes of this lesson only: 0 then 9, 9 is > 8 only once the
  // 0 has left the window.
  c.add_episode(0);
  c.add_episode(9);
  EXPECT_FALSE(c.update(200));  // mean 4.5
  c.add_episode(9);
  EXPECT_TRUE(c.update(200));  // mean 9
  EXPECT_EQ(c.value(), 2);
  EXPECT_TRUE(c.last());
  for (int i = 0; i < 10; ++i) c.add_episode(1e9);
  EXPECT_FALSE(c.update(300)) << "the last lesson's criteria are unused";
}

TEST(Curriculum, ThresholdMustBeExceeded) {
  Curriculum c({lesson("a", 0, "reward", 5.0, 1), lesson("b", 1, "reward", 0, 1)}, 1000);
  c.add_episode(5.0);
  EXPECT_FALSE(c.update(10)) << "ML-Agents moves on when the measure is > the threshold";
  c.add_episode(5.5);
  EXPECT_TRUE(c.update(10));
}

TEST(Curriculum, ProgressGateIsStepsOverMaxSteps) {
  Curriculum c({lesson("a", 0, "progress", 0.25, 2), lesson("b", 3, "progress", 0.5, 0),
                lesson("c", 4, "reward", 0, 0)},
               1000);
  c.add_episode(0);
  EXPECT_FALSE(c.update(600)) << "min_lesson_length episodes first";
  c.add_episode(0);
  EXPECT_FALSE(c.update(250));
  EXPECT_TRUE(c.update(251));
  EXPECT_EQ(c.value(), 3);
  EXPECT_FALSE(c.update(500));
  EXPECT_TRUE(c.update(501)) << "min_lesson_length 0: no episode needed";
  EXPECT_EQ(c.value(), 4);
}

TEST(Curriculum, SignalSmoothingAsMlAgents) {
  // measure = 0.25 previous + 0.75 mean, the previous starting at 0.
  Curriculum c({lesson("a", 0, "reward", 9.0, 1, true), lesson("b", 1, "reward", 0, 1)}, 1000);
  c.add_episode(10);
  EXPECT_FALSE(c.update(1));
  EXPECT_DOUBLE_EQ(c.measure(), 7.5);
  c.add_episode(10);
  EXPECT_TRUE(c.update(2));  // 0.25 * 7.5 + 7.5 = 9.375
  EXPECT_DOUBLE_EQ(c.measure(), 9.375);
}

TEST(Curriculum, StartsAtAResumedLesson) {
  Curriculum c({lesson("a", 0, "reward", 1, 1), lesson("b", 5, "reward", 1, 1)}, 1000, 1);
  EXPECT_EQ(c.index(), 1);
  EXPECT_EQ(c.value(), 5);
  Curriculum clamped({lesson("a", 0, "reward", 1, 1)}, 1000, 7);
  EXPECT_EQ(clamped.index(), 0);
}

}  // namespace
}  // namespace foos::learning
