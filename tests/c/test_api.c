/*
 * test_api.c: the C API's contract, checked from C. Built by tests/test_c_library.py against
 * the generated reference library with -std=c99 -Wall -Wextra -Werror -O2. Prints one line per
 * failed check and a closing "N passed, N failed" line; exits non-zero on a failure.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pipeclamp.h"

static int passed = 0, failed = 0;

static void check(int ok, const char *what) {
  if (ok) {
    ++passed;
  } else {
    ++failed;
    printf("FAILED: %s\n", what);
  }
}

static int untouched(const double *out, int n) {
  int i;
  for (i = 0; i < n; ++i)
    if (out[i] != 12345.0) return 0;
  return 1;
}

static void fill(double *out, int n) {
  int i;
  for (i = 0; i < n; ++i) out[i] = 12345.0;
}

int main(void) {
  double out[PIPECLAMP_FULL_N], full[PIPECLAMP_FULL_N], params[PIPECLAMP_EQ1_N_PARAMS], p3[PIPECLAMP_EQ3_N_PARAMS];
  double s[3] = {0.21, 0.22, 0.23}, zero = 0.0, bad[2] = {0.21, 0.5};
  double many[PIPECLAMP_FULL_N * 3];
  size_t where = 99;
  int i, rc;

  /* success, and eval agrees with eval_full */
  rc = pipeclamp_master_eval(0.22, 0.013, 0.1, 2.0, out);
  check(rc == PIPECLAMP_OK, "master eval returns 0 inside the stroke");
  rc = pipeclamp_master_eval_full(0.22, 0.013, 0.1, 2.0, full);
  check(rc == PIPECLAMP_OK, "master eval_full returns 0");
  for (i = 0; i < PIPECLAMP_EVAL_N; ++i) check(out[i] == full[i], "eval and eval_full agree");
  check(pipeclamp_master_eval(PIPECLAMP_MASTER_S_MIN, 0, 0, 0, out) == 0, "the stroke start is inside");
  check(pipeclamp_master_eval(PIPECLAMP_MASTER_S_MAX, 0, 0, 0, out) == 0, "the stroke end is inside");

  /* error codes, out untouched */
  fill(out, PIPECLAMP_EVAL_N);
  check(pipeclamp_master_eval(NAN, 0, 0, 0, out) == PIPECLAMP_E_NOT_FINITE && untouched(out, PIPECLAMP_EVAL_N), "NaN s");
  check(pipeclamp_master_eval(0.22, INFINITY, 0, 0, out) == PIPECLAMP_E_NOT_FINITE && untouched(out, PIPECLAMP_EVAL_N), "inf sdot");
  check(pipeclamp_master_eval(0.22, 0, -INFINITY, 0, out) == PIPECLAMP_E_NOT_FINITE, "inf sddot");
  check(pipeclamp_master_eval(0.22, 0, 0, NAN, out) == PIPECLAMP_E_NOT_FINITE, "NaN moment");
  check(pipeclamp_master_eval(PIPECLAMP_MASTER_S_MAX + 1e-9, 0, 0, 0, out) == PIPECLAMP_E_STROKE && untouched(out, PIPECLAMP_EVAL_N), "beyond the stroke");
  check(pipeclamp_master_eval(PIPECLAMP_MASTER_S_MIN - 1e-9, 0, 0, 0, out) == PIPECLAMP_E_STROKE, "before the stroke");
  check(pipeclamp_adjusting_eval(0.0, 0, 0, 0, out) == PIPECLAMP_E_STROKE, "adjusting before its stroke");
  fill(full, PIPECLAMP_FULL_N);
  check(pipeclamp_positioning_eval_full(1.0, 0, 0, 0, full) == PIPECLAMP_E_STROKE && untouched(full, PIPECLAMP_FULL_N), "eval_full beyond");
  fill(out, PIPECLAMP_EVAL_N);
  check(pipeclamp_master_eval(0.22, 1e200, 0, 0, out) == PIPECLAMP_E_RANGE && untouched(out, PIPECLAMP_EVAL_N), "overflowing sdot");
  check(pipeclamp_master_eval(0.22, 0, 0, 1e308, out) == PIPECLAMP_E_RANGE && untouched(out, PIPECLAMP_EVAL_N), "overflowing moment");
  fill(full, PIPECLAMP_FULL_N);
  check(pipeclamp_master_eval_full(0.22, 0, 1e308, 1e308, full) == PIPECLAMP_E_RANGE && untouched(full, PIPECLAMP_FULL_N), "overflowing eval_full");

  /* arrays: increments, layout, the failing index */
  rc = pipeclamp_master_eval_n(3, s, 1, &zero, 0, &zero, 0, &zero, 0, many, 3, &where);
  check(rc == 0, "eval_n returns 0");
  for (i = 0; i < 3; ++i) {
    pipeclamp_master_eval_full(s[i], 0, 0, 0, full);
    check(many[PIPECLAMP_OUT_PHI1 * 3 + i] == full[PIPECLAMP_OUT_PHI1], "eval_n phi1 layout");
    check(many[PIPECLAMP_OUT_D2PHI1_DS2 * 3 + i] == full[PIPECLAMP_OUT_D2PHI1_DS2], "eval_n last row layout");
  }
  rc = pipeclamp_master_eval_n(2, bad, 1, &zero, 0, &zero, 0, &zero, 0, many, 2, &where);
  check(rc == PIPECLAMP_E_STROKE && where == 1, "eval_n reports the failing point");

  /* parametric: the design's parameters give the specialized results */
  pipeclamp_master_params(params);
  rc = pipeclamp_eq1_eval_parametric(params, 0.22, 0.013, 0.1, 2.0, full);
  pipeclamp_master_eval(0.22, 0.013, 0.1, 2.0, out);
  check(rc == 0, "parametric returns 0");
  for (i = 0; i < PIPECLAMP_EVAL_N; ++i)
    check(fabs(out[i] - full[i]) <= 1e-12 * (fabs(out[i]) + 1e-300) + 1e-15, "parametric equals specialized");
  pipeclamp_adjusting_params(p3);
  check(pipeclamp_eq3_eval_parametric(p3, 0.08, 0, 0, 0, out) == 0, "eq3 parametric");
  check(pipeclamp_eq1_eval_parametric(params, 1.0, 0, 0, 0, out) == PIPECLAMP_E_NO_CLOSURE, "no closure far out");
  fill(out, PIPECLAMP_EVAL_N);
  params[3] = 0.0; /* branch */
  check(pipeclamp_eq1_eval_parametric(params, 0.22, 0, 0, 0, out) == PIPECLAMP_E_PARAM && untouched(out, PIPECLAMP_EVAL_N), "branch 0");
  params[3] = 1.0;
  params[0] = -0.1; /* l1 */
  check(pipeclamp_eq1_eval_parametric(params, 0.22, 0, 0, 0, out) == PIPECLAMP_E_PARAM, "negative l1");
  params[0] = NAN;
  check(pipeclamp_eq1_eval_parametric(params, 0.22, 0, 0, 0, out) == PIPECLAMP_E_NOT_FINITE, "NaN parameter");
  pipeclamp_master_params(params);
  check(pipeclamp_eq1_eval_parametric(params, NAN, 0, 0, 0, out) == PIPECLAMP_E_NOT_FINITE, "parametric NaN s");
  fill(out, PIPECLAMP_EVAL_N);
  check(pipeclamp_eq1_eval_parametric(params, 0.22, 1e200, 0, 0, out) == PIPECLAMP_E_RANGE && untouched(out, PIPECLAMP_EVAL_N), "parametric overflow");

  printf("%d passed, %d failed\n", passed, failed);
  return failed != 0;
}
