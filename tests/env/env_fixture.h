// Shared helpers for env tests: MuJoCo warnings fail the test.
#pragma once

#include <gtest/gtest.h>

#include "tdes/core/mujoco.h"
#include "tdes/env/vec_env.h"

namespace tdes::testing {

// Fails the current test if any env's mjData or MuJoCo's global hook reported a warning.
inline void ExpectNoMujocoWarnings(VecEnv& envs, long global_before) {
  for (int i = 0; i < envs.num_envs(); ++i) {
    const mjData* d = envs.env(i).data();
    for (int w = 0; w < mjNWARNING; ++w) {
      EXPECT_EQ(d->warning[w].number, 0) << "env " << i << " warning " << w;
    }
  }
  EXPECT_EQ(MujocoWarningCount(), global_before);
}

}  // namespace tdes::testing
