/*
 * test_planner.c: the minimum-time planner's contract, checked from C (pipeclamp_<hand>_min_time).
 * Built by tests/test_planner.py against the generated reference library with -std=c99 -Wall
 * -Wextra -Werror -O2. Prints one line per failed check and a closing "N passed, N failed" line;
 * exits non-zero on a failure.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pipeclamp.h"

#define N 200
#define FILL 12345.0

static int passed = 0, failed = 0;

static void check(int ok, const char *what) {
  if (ok) {
    ++passed;
  } else {
    ++failed;
    printf("FAILED: %s\n", what);
  }
}

static void fill(double *x, int n) {
  int i;
  for (i = 0; i < n; ++i) x[i] = FILL;
}

static int untouched(const double *x, int n) {
  int i;
  for (i = 0; i < n; ++i)
    if (x[i] != FILL) return 0;
  return 1;
}

static pipeclamp_limits limits20(void) {
  pipeclamp_limits L;
  L.force_max = 20.0;
  L.force_min = -20.0;
  L.speed_max = 0.013;
  L.speed_min = -0.0163;
  L.accel_max = INFINITY;
  L.moment = 0.3;
  L.start_speed = 0.0;
  L.end_speed = 0.0;
  return L;
}

/* a refused call leaves every output untouched */
static int refused(int expect, double s0, double s1, const pipeclamp_limits *L, size_t n) {
  double d = FILL, t[N + 1], s[N + 1], v[N + 1], a[N + 1], f[N + 1];
  int rc;
  fill(t, N + 1);
  fill(s, N + 1);
  fill(v, N + 1);
  fill(a, N + 1);
  fill(f, N + 1);
  rc = pipeclamp_master_min_time(s0, s1, L, n, &d, t, s, v, a, f);
  return rc == expect && d == FILL && untouched(t, N + 1) && untouched(s, N + 1) && untouched(v, N + 1) &&
         untouched(a, N + 1) && untouched(f, N + 1);
}

int main(void) {
  static double t[N + 1], s[N + 1], v[N + 1], a[N + 1], f[N + 1], t2[N + 1], s2[N + 1], v2[N + 1];
  static double tr[N + 1], sr[N + 1], vr[N + 1], ar[N + 1], fr[N + 1];
  double out[PIPECLAMP_EVAL_N], params[PIPECLAMP_EQ1_N_PARAMS];
  const double s0 = PIPECLAMP_MASTER_S_MIN, s1 = PIPECLAMP_MASTER_S_MAX;
  pipeclamp_limits L = limits20(), B;
  double d, d2, dr, worst_f = 0.0, worst_kin = 0.0, worst_eval = 0.0;
  int k, rc, mono = 1;

  /* a rest-to-rest extension */
  rc = pipeclamp_master_min_time(s0, s1, &L, N, &d, t, s, v, a, f);
  check(rc == PIPECLAMP_OK, "master min_time returns 0");
  check(t[0] == 0.0 && s[0] == s0 && s[N] == s1 && v[0] == 0.0 && v[N] == 0.0, "ends: t0 = 0, s0, s1, at rest");
  check(d == t[N] && d > 0.0, "duration is t[n]");
  for (k = 0; k < N; ++k) {
    const double h = t[k + 1] - t[k];
    double e;
    if (!(h > 0.0 && s[k + 1] > s[k] && v[k] >= 0.0)) mono = 0;
    /* constant acceleration in each interval: the nodes follow from each other */
    e = fabs(s[k] + v[k] * h + 0.5 * a[k] * h * h - s[k + 1]) / (s1 - s0) + fabs(v[k] + a[k] * h - v[k + 1]) / 0.013;
    if (e > worst_kin) worst_kin = e;
  }
  check(mono, "time and s increase, sdot >= 0");
  check(worst_kin < 1e-9, "constant acceleration per interval links the nodes");
  for (k = 0; k <= N; ++k) {
    double e;
    if (f[k] > L.force_max * (1 + 1e-12) || f[k] < L.force_min * (1 + 1e-12)) worst_f = 1.0;
    if (v[k] > L.speed_max * (1 + 1e-12)) worst_f = 1.0;
    pipeclamp_master_eval(s[k], v[k], a[k], L.moment, out);
    e = fabs(out[PIPECLAMP_OUT_FORCE] - f[k]) / 20.0;
    if (e > worst_eval) worst_eval = e;
  }
  check(worst_f == 0.0, "force and speed limits hold at every node");
  check(worst_eval < 1e-12, "force[k] is pipeclamp_master_eval's at node k with sddot[k]");
  check(fabs(f[0] - L.force_max) < 1e-9 && fabs(f[N] - L.force_min) < 1e-9, "the force limits bind at the ends");

  /* sddot and force may be NULL; the rest is the same; the same call gives the same bytes */
  rc = pipeclamp_master_min_time(s0, s1, &L, N, &d2, t2, s2, v2, NULL, NULL);
  check(rc == 0 && d2 == d && memcmp(t, t2, sizeof t) == 0 && memcmp(s, s2, sizeof s) == 0 &&
            memcmp(v, v2, sizeof v) == 0, "NULL sddot and force: the same profile");

  /* re-planning from a node of the move: the rest of an optimal move is optimal (Bellman) */
  B = L;
  B.start_speed = v[N / 3];
  rc = pipeclamp_master_min_time(s[N / 3], s1, &B, N, &dr, tr, sr, vr, ar, fr);
  check(rc == 0 && sr[0] == s[N / 3] && vr[0] == v[N / 3], "re-planning from a moving start");
  check(fabs(dr - (d - t[N / 3])) < 2e-3 * d, "re-planned duration = the rest of the plan");
  /* re-planning to a nearer target while moving */
  B.start_speed = v[N / 2];
  rc = pipeclamp_master_min_time(s[N / 2], s[N / 2] + 0.004, &B, N, &dr, tr, sr, vr, ar, fr);
  check(rc == 0 && vr[N] == 0.0 && fabs(sr[N] - (s[N / 2] + 0.004)) < 1e-15, "re-planning to a nearer target");
  worst_f = 0.0;
  for (k = 0; k <= N; ++k)
    if (fr[k] > L.force_max * (1 + 1e-12) || fr[k] < L.force_min * (1 + 1e-12)) worst_f = 1.0;
  check(worst_f == 0.0, "the re-planned move keeps the force limits");

  /* a retraction */
  rc = pipeclamp_master_min_time(s1, s0, &L, N, &dr, tr, sr, vr, ar, fr);
  mono = rc == 0;
  for (k = 0; k < N; ++k)
    if (!(sr[k + 1] < sr[k] && vr[k] <= 0.0 && vr[k] >= L.speed_min * (1 + 1e-12))) mono = 0;
  check(mono, "a retraction: s decreases, speed_min <= sdot <= 0");

  /* an end speed */
  B = L;
  B.end_speed = 0.002;
  rc = pipeclamp_master_min_time(s0, s1, &B, N, &dr, tr, sr, vr, ar, fr);
  check(rc == 0 && vr[N] > 0.0 && vr[N] <= 0.002 * (1 + 1e-12) && dr < d, "end_speed: arrives moving, sooner");

  /* an acceleration limit */
  B = L;
  B.accel_max = 0.05;
  rc = pipeclamp_master_min_time(s0, s1, &B, N, &dr, tr, sr, vr, ar, fr);
  worst_f = 0.0;
  for (k = 0; k <= N; ++k)
    if (fabs(ar[k]) > 0.05 * (1 + 1e-12)) worst_f = 1.0;
  check(rc == 0 && worst_f == 0.0 && dr > d, "accel_max holds and slows the move");

  /* nothing to move */
  rc = pipeclamp_master_min_time(0.22, 0.22, &L, N, &dr, tr, sr, vr, ar, fr);
  check(rc == 0 && dr == 0.0 && tr[N] == 0.0 && sr[N] == 0.22 && vr[N] == 0.0, "s0 == s1: duration 0");

  /* the parametric planner with the design's parameters is the specialized one */
  pipeclamp_master_params(params);
  rc = pipeclamp_eq1_min_time_parametric(params, s0, s1, &L, N, &dr, tr, sr, vr, ar, fr);
  check(rc == 0 && fabs(dr - d) <= 1e-12 * d, "parametric planner = specialized planner");
  worst_f = 0.0;
  for (k = 0; k <= N; ++k)
    if (fabs(fr[k] - f[k]) > 1e-9 || fabs(vr[k] - v[k]) > 1e-12) worst_f = 1.0;
  check(worst_f == 0.0, "parametric profile = specialized profile");
  params[0] = -0.1;
  check(pipeclamp_eq1_min_time_parametric(params, s0, s1, &L, N, &dr, tr, sr, vr, ar, fr) == PIPECLAMP_E_PARAM,
        "parametric: a negative l1 is refused");
  pipeclamp_master_params(params);
  check(pipeclamp_eq1_min_time_parametric(params, 1.0, s1, &L, N, &dr, tr, sr, vr, ar, fr) == PIPECLAMP_E_NO_CLOSURE,
        "parametric: a start where the loop cannot close is refused");

  /* a moving start decides its feasibility by braking forward (the specialized planner), the
   * parametric one by a full backward pass: the same answers, near the edge of what can stop */
  {
    int agree = 1, some_ok = 0, some_refused = 0, i, j;
    double dp, ds;
    B = L;
    for (i = 0; i < 12; ++i) {
      const double from = s1 - 1e-4 * (i + 1) * (i + 1);
      for (j = 0; j < 12; ++j) {
        int r1, r2;
        B.start_speed = 0.0011 * (j + 1);
        r1 = pipeclamp_master_min_time(from, s1, &B, 60, &ds, tr, sr, vr, ar, fr);
        r2 = pipeclamp_eq1_min_time_parametric(params, from, s1, &B, 60, &dp, t2, s2, v2, NULL, NULL);
        if (r1 != r2 || (r1 == 0 && fabs(ds - dp) > 1e-12 * dp)) agree = 0;
        if (r1 == 0) some_ok = 1;
        if (r1 == PIPECLAMP_E_INFEASIBLE) some_refused = 1;
      }
    }
    check(agree && some_ok && some_refused, "braking forward and the full pass agree on what can stop");
  }
  /* a moment the force limits hold at one end of the positioning hand's stroke but not at the
   * other (its velocity ratio changes along it): refused by both planners, outputs untouched */
  {
    const double p0 = PIPECLAMP_POSITIONING_S_MIN, p1 = PIPECLAMP_POSITIONING_S_MAX;
    double full[PIPECLAMP_FULL_N], pp[PIPECLAMP_EQ1_N_PARAMS], ga, gb, dd = FILL;
    pipeclamp_positioning_eval_full(p0, 0, 0, 0, full);
    ga = fabs(full[PIPECLAMP_OUT_DPHI1_DS]);
    pipeclamp_positioning_eval_full(p1, 0, 0, 0, full);
    gb = fabs(full[PIPECLAMP_OUT_DPHI1_DS]);
    check(fabs(ga - gb) > 0.05 * ga, "the velocity ratio changes along the stroke");
    B = L;
    B.moment = 0.5 * (L.force_max / 2.0) * (1.0 / ga + 1.0 / gb); /* 2*M*g crosses force_max in between */
    fill(t2, N + 1);
    rc = pipeclamp_positioning_min_time(p0, p1, &B, N, &dd, t2, s2, v2, NULL, NULL);
    check(rc == PIPECLAMP_E_INFEASIBLE && dd == FILL && untouched(t2, N + 1), "a moment held at one end only: refused");
    pipeclamp_positioning_params(pp);
    rc = pipeclamp_eq1_min_time_parametric(pp, p0, p1, &B, N, &dd, t2, s2, v2, NULL, NULL);
    check(rc == PIPECLAMP_E_INFEASIBLE && dd == FILL && untouched(t2, N + 1), "parametric: the same, untouched");
    B.moment = 0.9 * (L.force_max / 2.0) / (ga > gb ? ga : gb); /* held everywhere */
    check(pipeclamp_positioning_min_time(p0, p1, &B, N, &dd, t2, s2, v2, NULL, NULL) == PIPECLAMP_OK,
          "a moment held everywhere: planned");
  }

  /* refused calls: the code, and nothing written */
  check(refused(PIPECLAMP_E_PARAM, s0, s1, NULL, N), "NULL limits");
  check(refused(PIPECLAMP_E_PARAM, s0, s1, &L, 0), "n = 0");
  check(pipeclamp_master_min_time(s0, s1, &L, N, NULL, t, s, v, a, f) == PIPECLAMP_E_PARAM, "NULL duration");
  check(pipeclamp_master_min_time(s0, s1, &L, N, &d, NULL, s, v, a, f) == PIPECLAMP_E_PARAM, "NULL t");
  check(refused(PIPECLAMP_E_NOT_FINITE, NAN, s1, &L, N), "NaN s0");
  check(refused(PIPECLAMP_E_NOT_FINITE, s0, INFINITY, &L, N), "infinite s1");
  check(refused(PIPECLAMP_E_STROKE, s0, s1 + 1e-9, &L, N), "s1 beyond the stroke");
  check(refused(PIPECLAMP_E_STROKE, s0 - 1e-9, s1, &L, N), "s0 before the stroke");
  B = L;
  B.force_max = 0.0;
  check(refused(PIPECLAMP_E_LIMITS, s0, s1, &B, N), "force_max = 0");
  B = L;
  B.force_min = 1.0;
  check(refused(PIPECLAMP_E_LIMITS, s0, s1, &B, N), "force_min > 0");
  B = L;
  B.speed_min = 0.0;
  check(refused(PIPECLAMP_E_LIMITS, s0, s1, &B, N), "speed_min = 0");
  B = L;
  B.accel_max = -1.0;
  check(refused(PIPECLAMP_E_LIMITS, s0, s1, &B, N), "accel_max < 0");
  B = L;
  B.accel_max = NAN;
  check(refused(PIPECLAMP_E_LIMITS, s0, s1, &B, N), "NaN accel_max");
  B = L;
  B.moment = INFINITY;
  check(refused(PIPECLAMP_E_LIMITS, s0, s1, &B, N), "infinite moment");
  B = L;
  B.end_speed = -0.001;
  check(refused(PIPECLAMP_E_LIMITS, s0, s1, &B, N), "negative end_speed");
  /* infeasible moves */
  B = L;
  B.moment = 5.0; /* more than the force limits hold at rest */
  check(refused(PIPECLAMP_E_INFEASIBLE, s0, s1, &B, N), "a moment the force limits cannot hold");
  B = L;
  B.start_speed = 0.013;
  check(refused(PIPECLAMP_E_INFEASIBLE, s1 - 1e-6, s1, &B, N), "too fast to stop by s1");
  B = L;
  B.start_speed = -0.005;
  check(refused(PIPECLAMP_E_INFEASIBLE, s0 + 0.01, s1, &B, N), "a start speed pointing away from s1");
  B = L;
  B.start_speed = 0.02;
  check(refused(PIPECLAMP_E_INFEASIBLE, s0, s1, &B, N), "a start speed above the speed limit");
  B = L;
  B.start_speed = 0.001;
  check(refused(PIPECLAMP_E_INFEASIBLE, 0.22, 0.22, &B, N), "moving, but nowhere to go");

  printf("%d passed, %d failed\n", passed, failed);
  return failed != 0;
}
