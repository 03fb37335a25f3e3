/* A C program using pdm_c.h: three people walking straight lines, observed every 0.4 s as a
 * people tracker would report them, go through the streaming tracker; their preferred speeds
 * must come back, hostile calls must give status codes and messages, the robot's complementary
 * parameters must meet d_des, and the simulator must move agents. Prints "N passed, N failed". */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pdm_c.h"

static int passed = 0, failed = 0;

static void check(int ok, const char* what) {
  if (ok) {
    ++passed;
  } else {
    ++failed;
    printf("FAILED: %s (last error: %s)\n", what, pdm_last_error());
  }
}

/* Person k walks along y = 2k at its speed; ids are not in order on purpose. */
static const int64_t kIds[3] = {7, 3, 11};
static const double kSpeeds[3] = {1.2, 1.4, 1.6};

static void feed(pdm_tracker* tracker, int frames) {
  for (int f = 0; f < frames; ++f) {
    const double t = 0.4 * f;
    pdm_observation obs[3];
    memset(obs, 0, sizeof obs);
    for (int k = 0; k < 3; ++k) {
      obs[k].id = kIds[k];
      obs[k].x_m = kSpeeds[k] * t;
      obs[k].y_m = 4.0 * k;
      obs[k].has_covariance = 1;
      obs[k].covariance_xx_m2 = obs[k].covariance_yy_m2 = 0.01;
    }
    if (pdm_tracker_observe(tracker, t, obs, 3) != PDM_OK) {
      check(0, "observe a valid frame");
      return;
    }
  }
}

static void hostile_calls(pdm_tracker* tracker) {
  pdm_observation obs = {1, 0.0, 0.0, 0, 0.0, 0.0, 0.0};
  check(pdm_tracker_observe(tracker, 1.0, &obs, 1) == PDM_ERROR_INPUT, "time going back");
  check(strlen(pdm_last_error()) > 0, "a message after an error");
  obs.x_m = NAN;
  check(pdm_tracker_observe(tracker, 100.0, &obs, 1) == PDM_ERROR_INPUT, "NaN position");
  pdm_observation twice[2] = {{1, 0.0, 0.0, 0, 0.0, 0.0, 0.0}, {1, 1.0, 0.0, 0, 0.0, 0.0, 0.0}};
  check(pdm_tracker_observe(tracker, 101.0, twice, 2) == PDM_ERROR_INPUT, "duplicate id");
  pdm_observation bad_cov = {1, 0.0, 0.0, 1, -1.0, 0.0, 1.0};
  check(pdm_tracker_observe(tracker, 102.0, &bad_cov, 1) == PDM_ERROR_INPUT, "negative variance");
  pdm_estimate e;
  check(pdm_tracker_estimate(tracker, 99, &e) == PDM_ERROR_NOT_FOUND, "unknown id");
  check(pdm_tracker_observe(NULL, 0.0, &obs, 1) == PDM_ERROR_INVALID_ARGUMENT, "NULL tracker");
}

static void tracker_part(const pdm_model* model) {
  pdm_tracker_settings settings;
  pdm_tracker_settings_default(&settings);
  check(settings.annotation_step_s == 0.4 && settings.seed == 1, "default settings");
  pdm_tracker* tracker = NULL;
  check(pdm_tracker_create(model, &settings, &tracker) == PDM_OK, "create the tracker");
  feed(tracker, 50);
  hostile_calls(tracker);
  size_t count = 0, frames = 0;
  pdm_estimate estimates[3];
  check(pdm_tracker_estimates(tracker, estimates, 1, &count) == PDM_ERROR_BUFFER_TOO_SMALL &&
            count == 3,
        "short buffer reports the count");
  check(pdm_tracker_estimates(tracker, estimates, 3, &count) == PDM_OK && count == 3, "estimates");
  check(pdm_tracker_frames_used(tracker, &frames) == PDM_OK && frames == 50, "50 frames used");
  check(estimates[0].id == 3 && estimates[1].id == 7 && estimates[2].id == 11, "sorted by id");
  double dominances[3];
  for (int i = 0; i < 3; ++i) {
    const pdm_estimate* e = &estimates[i];
    const int k = e->id == 7 ? 0 : e->id == 3 ? 1 : 2;
    printf("id %lld: pref_speed %.3f m/s (true %.1f), dominance %.3f [%.3f, %.3f]\n",
           (long long)e->id, e->parameters[4], kSpeeds[k], e->dominance, e->dominance_p05,
           e->dominance_p95);
    check(fabs(e->parameters[4] - kSpeeds[k]) < 0.15, "preferred speed recovered");
    check(e->frames_seen == 50 && e->dominance >= 0.0 && e->dominance <= 1.0, "estimate fields");
    dominances[i] = e->dominance;
  }
  double d_des = 0.0;
  check(pdm_desired_dominance(dominances, 3, &d_des) == PDM_OK, "d_des");
  pdm_robot_profile robot;
  pdm_robot_profile_default(&robot);
  pdm_complementary solution;
  check(pdm_solve_complementary(model, &robot, d_des, &solution) == PDM_OK, "solve");
  check(!solution.reachable || fabs(solution.achieved_dominance - d_des) < 1e-9, "meets d_des");
  printf("d_des %.4f: robot planning horizon %.2f s, pref speed %.2f m/s\n", d_des,
         solution.parameters[2], solution.parameters[4]);
  pdm_tracker_free(tracker);
}

static void world_part(void) {
  pdm_world* world = NULL;
  check(pdm_world_create(0.1f, 1, &world) == PDM_OK, "create the world");
  pdm_agent_settings a;
  pdm_agent_settings_default(&a);
  a.pref_speed_mps = 1.0f;
  uint32_t id0 = 0, id1 = 0;
  check(pdm_world_add_agent(world, &a, 0.0f, 0.0f, &id0) == PDM_OK, "add agent");
  check(pdm_world_add_agent(world, &a, 10.0f, 0.0f, &id1) == PDM_OK && id1 == 1, "add agent 2");
  check(pdm_world_set_goal(world, id0, 10.0f, 0.0f) == PDM_OK, "goal");
  check(pdm_world_set_pref_velocity(world, id1, -1.0f, 0.0f) == PDM_OK, "preferred velocity");
  check(pdm_world_step(world, 30) == PDM_OK, "step");
  float x0, y0, x1, y1;
  pdm_world_position(world, id0, &x0, &y0);
  pdm_world_position(world, id1, &x1, &y1);
  /* Head on: both move toward each other and keep their ORCA radii (1.5 m each) apart. */
  check(x0 > 0.5f && x1 < 9.5f && x1 - x0 > 3.0f, "agents walked toward each other");
  check(pdm_world_position(world, 5, &x0, &y0) == PDM_ERROR_NOT_FOUND, "unknown agent");
  a.radius_m = -1.0f;
  check(pdm_world_add_agent(world, &a, 0.0f, 0.0f, &id0) == PDM_ERROR_INPUT, "bad settings");
  pdm_world_free(world);
}

int main(void) {
  printf("pdmkit %s\n", pdm_version());
  size_t k = 9;
  check(pdm_parameter_index("timeHorizon", &k) == PDM_OK && k == 2, "parameter by name");
  check(strcmp(pdm_parameter_name(2), "planning_horizon") == 0, "parameter name");
  check(pdm_parameter_index("speed", &k) == PDM_ERROR_INPUT, "unknown parameter name");
  pdm_model* model = NULL;
  check(pdm_model_load("/nonexistent/model.json", &model) == PDM_ERROR_INPUT && model == NULL,
        "missing model file");
  check(pdm_model_load("paper", &model) == PDM_OK, "paper model");
  const double defaults[5] = {15.0, 10.0, 24.0, 0.8, 1.4};
  double d = -1.0;
  check(pdm_model_dominance(model, defaults, &d) == PDM_OK && d == 0.0, "dominance at defaults");
  tracker_part(model);
  world_part();
  pdm_model_free(model);
  printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
