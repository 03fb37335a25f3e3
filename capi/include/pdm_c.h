/* pdm_c.h: pdmkit's runtime as a C API, for other languages (ctypes, cffi, Rust, Julia) and ROS 2
 * nodes. docs/c-api.md describes the calls and how the types map onto ROS messages.
 *
 * Conventions:
 *  - Every function that can fail returns a pdm_status; PDM_OK is 0. No C++ exception crosses this
 *    boundary. After a failure pdm_last_error() gives a one-line message (per thread, valid until
 *    the next failing call on the same thread).
 *  - Objects are opaque handles created by pdm_*_create / pdm_model_load and released by the
 *    matching pdm_*_free (which accept NULL). A handle is not thread-safe: use one per thread or
 *    lock around calls; different handles may be used from different threads at once.
 *  - Units follow ROS (REP 103): times are stamps in seconds (double, one clock for a tracker),
 *    positions in metres in one fixed world frame (e.g. "map" or "odom"), speeds in m/s.
 *  - Motion parameters are arrays of PDM_PARAMETER_COUNT doubles in the paper's order:
 *    neighbor_dist (m), max_neighbors (count), planning_horizon (s), radius (m), pref_speed (m/s).
 */
#ifndef PDM_C_H
#define PDM_C_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define PDM_PARAMETER_COUNT 5

typedef enum pdm_status {
  PDM_OK = 0,
  PDM_ERROR_INVALID_ARGUMENT = 1, /* NULL handle or pointer, count or value out of range */
  PDM_ERROR_INPUT = 2,     /* bad data: a file, a field, an observation (message says which) */
  PDM_ERROR_NOT_FOUND = 3, /* an id the tracker does not know */
  PDM_ERROR_BUFFER_TOO_SMALL = 4, /* capacity below the count needed (the count is still written) */
  PDM_ERROR_OUT_OF_MEMORY = 5,
  PDM_ERROR_INTERNAL = 6
} pdm_status;

/* The message of the last failed call on this thread ("" when none). */
const char* pdm_last_error(void);
/* pdmkit's version, e.g. "0.1.0". */
const char* pdm_version(void);
/* A ROS builtin_interfaces/Time (sec, nanosec) as a stamp in seconds. */
static inline double pdm_stamp_from_ros_time(int32_t sec, uint32_t nanosec) {
  return (double)sec + (double)nanosec * 1e-9;
}

/* ---- motion parameters -------------------------------------------------------------------- */
/* The key of parameter k ("planning_horizon"), or NULL when k >= PDM_PARAMETER_COUNT. */
const char* pdm_parameter_name(size_t k);
/* The index of a parameter by key, the paper's label or RVO2's name. */
pdm_status pdm_parameter_index(const char* name, size_t* index);

/* ---- PDM models ------------------------------------------------------------------------------ */
typedef struct pdm_model pdm_model;
/* "paper" (built in) or a model.json written by `pdm fit`. */
pdm_status pdm_model_load(const char* name_or_path, pdm_model** model);
void pdm_model_free(pdm_model* model);
/* Dominance in [0, 1] of physical parameters (clamped to the study's box, d clamped to [0, 1]). */
pdm_status pdm_model_dominance(const pdm_model* model, const double parameters[PDM_PARAMETER_COUNT],
                               double* dominance);

/* ---- the complementary robot --------------------------------------------------------------- */
typedef struct pdm_robot_profile {
  double nominal[PDM_PARAMETER_COUNT]; /* the robot's preferred parameters */
  double weights[PDM_PARAMETER_COUNT]; /* cost weights (> 0) on normalised units */
  double lower[PDM_PARAMETER_COUNT];   /* hard limits, physical units */
  double upper[PDM_PARAMETER_COUNT];
  int integer_max_neighbors; /* non-zero: max_neighbors is rounded to an integer */
} pdm_robot_profile;
/* The robot of `pdm navigate` (nominal 15 m, 10, 12 s, 0.5 m, 1.3 m/s). */
void pdm_robot_profile_default(pdm_robot_profile* robot);

typedef struct pdm_complementary {
  double parameters[PDM_PARAMETER_COUNT]; /* the robot's parameters, inside its limits */
  double achieved_dominance;
  int reachable; /* 0: d_des is outside [reachable_min, reachable_max]; the nearest is used */
  double reachable_min;
  double reachable_max;
  double cost;
} pdm_complementary;
/* d_des = mean of 1 - clamp(d_i, 0, 1); PDM_ERROR_INVALID_ARGUMENT for count 0. */
pdm_status pdm_desired_dominance(const double* dominances, size_t count, double* desired);
pdm_status pdm_solve_complementary(const pdm_model* model, const pdm_robot_profile* robot,
                                   double desired_dominance, pdm_complementary* solution);

/* ---- the streaming tracker ----------------------------------------------------------------- */
/* One tracked person at one stamp, as in a people tracker's message (e.g. one entry of a
 * people_msgs/People or a tracked-object array): the track id, the position in metres in the
 * tracker's fixed frame and, optionally, the position covariance (the x/y block of a
 * geometry_msgs/PoseWithCovariance, m^2). */
typedef struct pdm_observation {
  int64_t id;
  double x_m;
  double y_m;
  int has_covariance;      /* 0: no covariance given */
  double covariance_xx_m2; /* with has_covariance: checked (finite, positive semi-definite); */
  double covariance_xy_m2; /* the likelihood uses the isotropic measurement_noise_m of the */
  double covariance_yy_m2; /* settings for every observation */
} pdm_observation;

typedef struct pdm_tracker_settings {
  uint64_t seed;              /* per-pedestrian random streams: hash(seed, id); default 1 */
  int threads;                /* worker threads; results do not depend on it; default 1 */
  double measurement_noise_m; /* sigma of the observed positions; default 0.1 */
  double annotation_step_s;   /* frames closer than this are thinned; default 0.4 */
} pdm_tracker_settings;
void pdm_tracker_settings_default(pdm_tracker_settings* settings);

typedef struct pdm_estimate {
  int64_t id;
  size_t frames_seen;
  double first_stamp_s;
  double last_stamp_s;
  double parameters[PDM_PARAMETER_COUNT];    /* posterior means, physical units */
  double parameters_sd[PDM_PARAMETER_COUNT]; /* posterior standard deviations */
  int identifiability[PDM_PARAMETER_COUNT];  /* 0 none (the prior), 1 weak, 2 identified */
  double dominance;                          /* posterior mean, [0, 1] */
  double dominance_sd;
  double dominance_p05;
  double dominance_p95;
} pdm_estimate;

typedef struct pdm_tracker pdm_tracker;
/* The tracker keeps its own copy of the model. settings may be NULL (the defaults). */
pdm_status pdm_tracker_create(const pdm_model* model, const pdm_tracker_settings* settings,
                              pdm_tracker** tracker);
void pdm_tracker_free(pdm_tracker* tracker);
/* One frame: every person seen at `stamp_s` (stamps strictly increasing, ids unique within a
 * frame, finite positions; PDM_ERROR_INPUT otherwise, and the tracker is unchanged). */
pdm_status pdm_tracker_observe(pdm_tracker* tracker, double stamp_s,
                               const pdm_observation* observations, size_t count);
/* The current estimate of one id (PDM_ERROR_NOT_FOUND for an id never observed). */
pdm_status pdm_tracker_estimate(const pdm_tracker* tracker, int64_t id, pdm_estimate* estimate);
/* All estimates, sorted by id. Writes the number into *count; PDM_ERROR_BUFFER_TOO_SMALL when it
 * exceeds capacity (call with capacity 0 to ask for the number). */
pdm_status pdm_tracker_estimates(const pdm_tracker* tracker, pdm_estimate* estimates,
                                 size_t capacity, size_t* count);
/* Frames used so far (after thinning to the annotation step). */
pdm_status pdm_tracker_frames_used(const pdm_tracker* tracker, size_t* frames);

/* ---- the ORCA crowd simulator (RVO2 semantics, float32 state) ------------------------------ */
typedef struct pdm_agent_settings {
  float neighbor_dist_m;
  int max_neighbors;
  float time_horizon_s;
  float time_horizon_obst_s;
  float radius_m;
  float max_speed_mps;
  float pref_speed_mps;
} pdm_agent_settings;
void pdm_agent_settings_default(pdm_agent_settings* settings);

typedef struct pdm_world pdm_world;
pdm_status pdm_world_create(float time_step_s, int threads, pdm_world** world);
void pdm_world_free(pdm_world* world);
pdm_status pdm_world_add_agent(pdm_world* world, const pdm_agent_settings* settings, float x_m,
                               float y_m, uint32_t* agent);
/* A polygon, vertices counter-clockwise as x0, y0, x1, y1, ...; 2 vertices: a segment. */
pdm_status pdm_world_add_obstacle(pdm_world* world, const float* xy_m, size_t vertices);
pdm_status pdm_world_set_goal(pdm_world* world, uint32_t agent, float x_m, float y_m);
/* Clears the agent's goal. */
pdm_status pdm_world_set_pref_velocity(pdm_world* world, uint32_t agent, float vx_mps,
                                       float vy_mps);
pdm_status pdm_world_step(pdm_world* world, int steps);
pdm_status pdm_world_agent_count(const pdm_world* world, size_t* count);
pdm_status pdm_world_position(const pdm_world* world, uint32_t agent, float* x_m, float* y_m);
pdm_status pdm_world_velocity(const pdm_world* world, uint32_t agent, float* vx_mps, float* vy_mps);
pdm_status pdm_world_time(const pdm_world* world, double* time_s);

#ifdef __cplusplus
}
#endif

#endif /* PDM_C_H */
