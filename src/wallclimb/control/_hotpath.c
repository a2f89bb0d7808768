/* wallclimb's per-tick feed-forward and PD controls, in C (called through ctypes).
 *
 * One call per control tick computes, from the live MjData arrays:
 *   1. the world axis a_i of every actuated DOF (hinge axis or ball gear, in its child body frame);
 *   2. gravity compensation, Sec. V-C:      tau_i  = a_i . ((c_i - q_i) x (M_i |g| z))
 *   3. grip support (control/support.py):   f = effort-optimal (wc_distribute) or least-norm grip forces
 *                                           for the desired wrench b,
 *                                           tau_i -= a_i . ((p_k - q_i) x f_k) over each grip's path
 *   4. touch-wall (Eq. 3, Sec. V-D):        F = kp (p_w - p) - kd v at each reaching effector site p,
 *                                           tau_i += s a_i . ((p - q_i) x F) over the limb chain, with the
 *                                           strength bound s of touch_wall.strength_scale (1 without it)
 *   5. the actuator controls:               u = L + tau / kp + clip(m_a (q_d - L) + sum_b G_b log(q_b^-1 q_d,b), +-e_max)
 * Steps 2-4 are Eq. 2 (Jacobian transpose) written out; tests check them against MuJoCo's own
 * Jacobians (mj_jac, mj_jacSite) and mj_rne, through the numpy oracles in tests/oracles/. This file is the
 * only implementation of these laws; control/kernel.py is its binding.
 */
#include <math.h>
#include <stddef.h>
#include <string.h>
#include <time.h>

#include <mujoco/mujoco.h> /* MuJoCo's types; its functions are called through pointers (wc_loop) */

#define WC_MAX_EFFECTORS 4
#define WC_MAX_NU 64
#define WC_MAX_VARS 24      /* 3 x the hot path's 8 gripping points */
#define WC_MAX_ROWS 48      /* linear rows plus the cuts of every capped effector */
#define WC_MAX_CUTS 6       /* grip_distribution.MAX_CUTS */
#define WC_MAX_STEPS 64     /* grip_distribution.MAX_STEPS */
#define WC_TOLERANCE_BW 1e-9
#define WC_RIDGE 1e-12
#define WC_CUT_TOLERANCE 1e-9

typedef struct {
  int nu;     /* actuated DOFs */
  int nball;  /* ball joints */
  /* live MjData arrays */
  const double* xmat;          /* nbody x 9 */
  const double* xanchor;       /* njnt x 3 */
  const double* subtree_com;   /* nbody x 3 */
  const double* subtree_linvel;/* nbody x 3 (after mj_subtreeVel) */
  const double* cvel;          /* nbody x 6 */
  const double* qpos;
  const double* actuator_length;
  double* ctrl;
  /* model constants */
  const int* dof_body;         /* nu */
  const int* dof_joint;        /* nu */
  const double* dof_axis;      /* nu x 3, child-body frame */
  const double* dof_mass;      /* nu, subtree mass */
  const double* inv_kp;        /* nu */
  const int* ball_qadr;        /* nball */
  const int* ball_acts;        /* nball x 3 */
  const double* ball_gear;     /* nball x 3 x 3, row k = gear of actuator k */
  int root_body;
  int torso_body;
  double weight_n;             /* M |g| */
  double gravity;              /* |g| */
  /* posture gains (absolute), targets */
  double kx, dx, ky, dy, kr, dr;
  double wall_distance_m, line_y_m;
  /* grips: the current layout (set by Python when grips change) */
  int npoints;
  const double* points;        /* npoints x 3, world */
  const double* weights;       /* npoints */
  const int* point_effector;   /* npoints: effector index */
  const unsigned char* path_mask; /* neff x nu: DOF i moves effector e's body */
  const double* centroid;      /* 3 */
  const double* inverse;       /* 6: symmetric 3x3 inverse (xx, xy, xz, yy, yz, zz) */
  double sum_weights;
  /* touch-wall forces of reaching effectors (set by Python each tick) */
  int ntouch;
  double* touch_points;        /* ntouch x 3, out: the effector sites */
  double* touch_forces;        /* ntouch x 3, out: the reaching forces, times the bound */
  const unsigned char* touch_mask; /* ntouch x nu: the limb chain */
  /* PD targets (owned by Python) */
  const double* angle;         /* nu, hinge targets */
  const double* angle_mask;    /* nu */
  const double* spring_max;    /* nu: bound of the spring's position error (inf: none) */
  const double* target_quat;   /* nball x 4 */
  const unsigned char* ball_active; /* nball: 0 when the ball follows its current pose */
  /* pose metrics (control/pose_metric.py): limb parts' orientation vs desired, relative to parent */
  const double* xquat;         /* nbody x 4 */
  int npose;
  const int* pose_parent;      /* npose */
  const int* pose_parts;       /* npose x 3 */
  const double* pose_desired;  /* npose x 3 x 4: desired parent^-1 * part */
  double* pose_out;            /* npose, radians */
  /* outputs / work */
  double* axis_world;          /* nu x 3 */
  double* feedforward;         /* nu */
  double* grip_force;          /* neff x 3 */
  double* wrench;              /* 6 */
  /* effort-optimal distribution (control/grip_distribution.py; oracle tests/oracles/grip_distribution.py) */
  int distribution;            /* 0: least-norm (wc_support), 1: effort (wc_distribute) */
  const double* inv_limit;     /* nu: 1 / strength */
  const double* wrench_weights;/* 6: (priority / scale)^2 */
  double regularisation;       /* rho / (M g)^2, divided by each point's weight */
  double effort_weight;        /* alpha of the layout: 1, or two_grip_effort_weight with two grips */
  int nrows;                   /* linear rows on effector totals */
  const int* row_effector;     /* nrows */
  const double* row_dir;       /* nrows x 3 */
  const double* row_bound;     /* nrows */
  double* caps;          /* neff: magnitude cap, N (inf: none) */
  double* point_force;         /* out: npoints x 3 */
  int sweeps;                  /* out: rows the active set took in during the last solve */
  /* touch-wall strength bound (oracle: tests/oracles/touch_wall.py, strength_scale) */
  int touch_bounded;           /* 0: Eq. 3 as is */
  double touch_fraction;       /* f: share of each chain joint's strength the force may need */
  const double* actuator_velocity; /* live */
  const double* bias_velocity; /* nu: biasprm[:, 2] = -kd, so the damping torque is bias_velocity * v */
  const double* limit;         /* nu: strength, N m */
  double* touch_scale;         /* out: ntouch, the factor s applied to each touch force */
  /* touch-wall force, Eq. 3 (oracle: tests/oracles/touch_wall.py) */
  const double* site_xpos;     /* live, nsite x 3 */
  const int* touch_effector;   /* ntouch: effector of each touch force (set by Python with the reaching set) */
  const int* effector_site;    /* neff */
  const int* effector_root;    /* neff: body_rootid of the site's body (cvel is about its subtree COM) */
  const int* effector_body;    /* neff: the site's body */
  const double* touch_kp;      /* neff: N/m */
  const double* touch_kd;      /* neff: N s/m */
  double y_min, y_max, z_min, z_max; /* the wall face's extent, less its margin */
  /* a route's target law (control/touch_target.py): per effector, a target point p* and the face normal n */
  const unsigned char* target_given; /* neff: 1 where the effector reaches for a target point, 0: the wall */
  const double* target_point;  /* neff x 3, world */
  const double* target_normal; /* neff x 3, unit */
  double approach_m;           /* farther than this from p* along the face, aim at p* + standoff_m n */
  double standoff_m;
  const double* damping_max;   /* nu: bound of the damping torque kd |v|, N m (inf: none; PdTargets.damping_max) */
  int nv;
  const double* qvel;          /* live, nv */
  const double* velocity_map;  /* nu x nv: v = G qvel (PdTargets.velocity_map; actuator_velocity is a step old) */
} wc_hot;

/* DOF i's share of J^T F for a force f at world point p: axis . ((p - anchor) x f). */
static inline double axis_moment(const wc_hot* h, int i, const double* p, const double* f) {
  const double* a = h->axis_world + 3 * i;
  const double* q = h->xanchor + 3 * h->dof_joint[i];
  double rx = p[0] - q[0], ry = p[1] - q[1], rz = p[2] - q[2];
  double mx = ry * f[2] - rz * f[1], my = rz * f[0] - rx * f[2], mz = rx * f[1] - ry * f[0];
  return a[0] * mx + a[1] * my + a[2] * mz;
}

static void point_force(const wc_hot* h, const double* p, const double* f, double sign, const unsigned char* mask) {
  for (int i = 0; i < h->nu; i++) {
    if (!mask[i]) continue;
    h->feedforward[i] += sign * axis_moment(h, i, p, f);
  }
}

void wc_frames(wc_hot* h) {
  for (int i = 0; i < h->nu; i++) {
    const double* R = h->xmat + 9 * h->dof_body[i];
    const double* l = h->dof_axis + 3 * i;
    double* a = h->axis_world + 3 * i;
    a[0] = R[0] * l[0] + R[1] * l[1] + R[2] * l[2];
    a[1] = R[3] * l[0] + R[4] * l[1] + R[5] * l[2];
    a[2] = R[6] * l[0] + R[7] * l[1] + R[8] * l[2];
  }
}

void wc_gravity(wc_hot* h) {
  for (int i = 0; i < h->nu; i++) {
    const double* a = h->axis_world + 3 * i;
    const double* c = h->subtree_com + 3 * h->dof_body[i];
    const double* q = h->xanchor + 3 * h->dof_joint[i];
    double rx = c[0] - q[0], ry = c[1] - q[1];
    h->feedforward[i] = h->dof_mass[i] * h->gravity * (a[0] * ry - a[1] * rx);
  }
}

void wc_wrench(wc_hot* h) {
  const double* com = h->subtree_com + 3 * h->root_body;
  const double* v = h->subtree_linvel + 3 * h->root_body;
  const double* R = h->xmat + 9 * h->torso_body;
  const double* w = h->cvel + 6 * h->torso_body;
  double* b = h->wrench;
  b[0] = -h->kx * (com[0] + h->wall_distance_m) - h->dx * v[0];
  b[1] = -h->ky * (com[1] - h->line_y_m) - h->dy * v[1];
  b[2] = h->weight_n;
  b[3] = -0.5 * h->kr * (R[7] - R[5]) - h->dr * w[0];
  b[4] = -0.5 * h->kr * (R[2] - R[6]) - h->dr * w[1];
  b[5] = -0.5 * h->kr * (R[3] - R[1]) - h->dr * w[2];
}

/* The weighted least-norm split of the desired wrench b over n gripping points p_k with weights w_k
 * (control/grip_layout.py): about the weighted centroid pb, with d = pb - c (c the whole-body COM) and the
 * layout's inverse 3x3 I (six entries, row-major upper triangle),
 *   y_f = b_f / sum w,  y_m = I (b_m - d x b_f),  f_k = w_k (y_f + y_m x (p_k - pb)).
 * f: n x 3, the wall's force on each point. */
void wc_least_norm(int n, const double* points, const double* weights, const double* pb, const double* I,
                   double sum_weights, const double* com, const double* b, double* f) {
  double dx = pb[0] - com[0], dy = pb[1] - com[1], dz = pb[2] - com[2];
  double m0 = b[3] - (dy * b[2] - dz * b[1]);
  double m1 = b[4] - (dz * b[0] - dx * b[2]);
  double m2 = b[5] - (dx * b[1] - dy * b[0]);
  double yx = I[0] * m0 + I[1] * m1 + I[2] * m2;
  double yy = I[1] * m0 + I[3] * m1 + I[4] * m2;
  double yz = I[2] * m0 + I[4] * m1 + I[5] * m2;
  double gx = b[0] / sum_weights, gy = b[1] / sum_weights, gz = b[2] / sum_weights;
  for (int k = 0; k < n; k++) {
    const double* p = points + 3 * k;
    double x = p[0] - pb[0], y = p[1] - pb[1], z = p[2] - pb[2], w = weights[k];
    f[3 * k] = w * (yy * z - yz * y + gx);
    f[3 * k + 1] = w * (yz * x - yx * z + gy);
    f[3 * k + 2] = w * (yx * y - yy * x + gz);
  }
}

void wc_support(wc_hot* h) {
  memset(h->grip_force, 0, sizeof(double) * 3 * WC_MAX_EFFECTORS);
  if (h->npoints <= 0) return;
  double f[WC_MAX_VARS];
  wc_least_norm(h->npoints, h->points, h->weights, h->centroid, h->inverse, h->sum_weights,
                h->subtree_com + 3 * h->root_body, h->wrench, f);
  for (int k = 0; k < h->npoints; k++) {
    int e = h->point_effector[k];
    h->grip_force[3 * e] += f[3 * k];
    h->grip_force[3 * e + 1] += f[3 * k + 1];
    h->grip_force[3 * e + 2] += f[3 * k + 2];
    point_force(h, h->points + 3 * k, f + 3 * k, -1.0, h->path_mask + h->nu * e); /* the reaction, through the support path */
  }
}

/* x = (L L^T)^-1 b; b[i] = 0 for i < first (then x[i] = 0 there: the forward pass starts at first). */
static void chol_solve(const double* L, int n, const double* b, double* x, int first) {
  for (int i = 0; i < first; i++) x[i] = 0.0;
  for (int i = first; i < n; i++) {
    double s = b[i];
    for (int k = first; k < i; k++) s -= L[i * n + k] * x[k];
    x[i] = s / L[i * n + i];
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = x[i];
    for (int k = i + 1; k < n; k++) s -= L[k * n + i] * x[k];
    x[i] = s / L[i * n + i];
  }
}

/* The rows C f <= d of the effort solve. Row j's c_j is nonzero only at its effector's points: cz[j]
 * lists those entries, in order, and the dot products c_j . x sum over them alone, in the same order as
 * over all n (the zeros add nothing), so that every product and sum is the one of the full dot.
 * cv[j][k] = c_j . v_k and cf0[j] = c_j . f0 are computed once per solve (cvk[j][k], cf0_set[j]: whether). */
typedef struct {
  int n, nrows, nact;
  double c[WC_MAX_ROWS][WC_MAX_VARS];
  double v[WC_MAX_ROWS][WC_MAX_VARS];
  double q[WC_MAX_ROWS], bound[WC_MAX_ROWS];
  int act[WC_MAX_ROWS];
  int ncz[WC_MAX_ROWS], cz[WC_MAX_ROWS][WC_MAX_VARS];
  double cv[WC_MAX_ROWS][WC_MAX_ROWS], cf0[WC_MAX_ROWS];
  unsigned char cvk[WC_MAX_ROWS][WC_MAX_ROWS], cf0_set[WC_MAX_ROWS];
  double Q[WC_MAX_ROWS * WC_MAX_ROWS];
} wc_rows;

/* c_j . x over c_j's nonzero entries. */
static double row_dot(const wc_rows* R, int j, const double* x) {
  const double* c = R->c[j];
  const int* z = R->cz[j];
  double s = 0.0;
  for (int i = 0; i < R->ncz[j]; i++) s += c[z[i]] * x[z[i]];
  return s;
}

static double row_v(wc_rows* R, int j, int k) {
  if (!R->cvk[j][k]) {
    R->cv[j][k] = row_dot(R, j, R->v[k]);
    R->cvk[j][k] = 1;
  }
  return R->cv[j][k];
}

/* x = M^-1 b by Gaussian elimination with partial pivoting (M: m x m, overwritten; b overwritten). */
static void gauss_solve(double* M, double* b, int m, double* x) {
  for (int k = 0; k < m; k++) {
    int p = k;
    for (int i = k + 1; i < m; i++)
      if (fabs(M[i * m + k]) > fabs(M[p * m + k])) p = i;
    if (p != k) {
      for (int j = 0; j < m; j++) {
        double t = M[k * m + j];
        M[k * m + j] = M[p * m + j];
        M[p * m + j] = t;
      }
      double t = b[k];
      b[k] = b[p];
      b[p] = t;
    }
    for (int i = k + 1; i < m; i++) {
      double l = M[i * m + k] / M[k * m + k];
      for (int j = k; j < m; j++) M[i * m + j] -= l * M[k * m + j];
      b[i] -= l * b[k];
    }
  }
  for (int i = m - 1; i >= 0; i--) {
    double s = b[i];
    for (int j = i + 1; j < m; j++) s -= M[i * m + j] * x[j];
    x[i] = s / M[i * m + i];
  }
}

/* f = f0 - sum_A lam_j H^-1 c_j, lam >= 0 from the active rows' dual system; the rows of negative
 * multipliers leave the active set, most negative first (grip_distribution._multipliers_times). */
static void multipliers_times(wc_rows* R, const double* f0, double* f) {
  int n = R->n;
  double lam[WC_MAX_ROWS], rhs[WC_MAX_ROWS];
  int m;
  while ((m = R->nact) > 0) {
    double maxd = 0.0;
    for (int a = 0; a < m; a++) {
      for (int b = 0; b < m; b++) R->Q[a * m + b] = row_v(R, R->act[a], R->act[b]);
      if (R->Q[a * m + a] > maxd) maxd = R->Q[a * m + a];
    }
    for (int a = 0; a < m; a++) {
      int j = R->act[a];
      R->Q[a * m + a] += WC_RIDGE * maxd;
      if (!R->cf0_set[j]) {
        R->cf0[j] = row_dot(R, j, f0);
        R->cf0_set[j] = 1;
      }
      rhs[a] = R->cf0[j] - R->bound[j];
    }
    gauss_solve(R->Q, rhs, m, lam);
    int k = 0;
    for (int a = 1; a < m; a++)
      if (lam[a] < lam[k]) k = a;
    if (lam[k] >= 0.0) break;
    for (int a = k; a < m - 1; a++) R->act[a] = R->act[a + 1];
    R->nact--;
  }
  for (int v = 0; v < n; v++) f[v] = f0[v];
  for (int a = 0; a < R->nact; a++)
    for (int v = 0; v < n; v++) f[v] -= lam[a] * R->v[R->act[a]][v];
}

/* The dual active set of grip_distribution._active_set: take in the most violated row until none is
 * violated by more than tol. */
static void active_set(wc_rows* R, const double* f0, double* f, double tol, int* steps) {
  multipliers_times(R, f0, f);
  for (int it = 0; it < WC_MAX_STEPS; it++) {
    double worst = tol;
    int wj = -1;
    for (int j = 0; j < R->nrows; j++) {
      int in = 0;
      for (int a = 0; a < R->nact; a++)
        if (R->act[a] == j) in = 1;
      if (in) continue;
      double viol = row_dot(R, j, f) - R->bound[j];
      if (viol > worst) {
        worst = viol;
        wj = j;
      }
    }
    if (wj < 0) break;
    R->act[R->nact++] = wj;
    (*steps)++;
    multipliers_times(R, f0, f);
  }
}

static void add_row(wc_rows* R, const wc_hot* h, const double* L, int e, const double* dir, double bound) {
  if (R->nrows >= WC_MAX_ROWS) return;
  int j = R->nrows++;
  double* c = R->c[j];
  int nz = 0;
  for (int v = 0; v < R->n; v++) c[v] = 0.0;
  for (int k = 0; k < h->npoints; k++)
    if (h->point_effector[k] == e) {
      c[3 * k] = dir[0];
      c[3 * k + 1] = dir[1];
      c[3 * k + 2] = dir[2];
      R->cz[j][nz++] = 3 * k;
      R->cz[j][nz++] = 3 * k + 1;
      R->cz[j][nz++] = 3 * k + 2;
    }
  R->ncz[j] = nz;
  chol_solve(L, R->n, c, R->v[j], nz ? R->cz[j][0] : R->n);
  R->q[j] = row_dot(R, j, R->v[j]);
  R->bound[j] = bound;
  R->cf0_set[j] = 0;
  for (int k = 0; k <= j; k++) R->cvk[j][k] = R->cvk[k][j] = 0;
}

/* Effort-optimal grip forces: min alpha sum_i ((tau_g,i - g_i . f) / tau_max,i)^2 + |W (A f - b)|^2 + sum_k rho/w_k |f_k|^2
 * subject to C f <= d (linear rows, then cutting planes of the magnitude caps); Cholesky for the
 * unconstrained optimum, a dual active set for the rows. Oracle: tests/oracles/grip_distribution.py, solve. */
void wc_distribute(wc_hot* h) {
  memset(h->grip_force, 0, sizeof(double) * 3 * WC_MAX_EFFECTORS);
  h->sweeps = 0;
  int np = h->npoints, nu = h->nu, n = 3 * np;
  if (np <= 0) return;
  static __thread double G[WC_MAX_NU][WC_MAX_VARS];
  static __thread wc_rows R;
  double A[6][WC_MAX_VARS], H[WC_MAX_VARS * WC_MAX_VARS], L[WC_MAX_VARS * WC_MAX_VARS], r[WC_MAX_VARS];
  double f[WC_MAX_VARS], w[WC_MAX_NU];
  const double* com = h->subtree_com + 3 * h->root_body;
  for (int i = 0; i < nu; i++) {
    w[i] = h->inv_limit[i] * h->inv_limit[i];
    for (int v = 0; v < n; v++) G[i][v] = 0.0;
  }
  for (int k = 0; k < np; k++) {
    const double* p = h->points + 3 * k;
    const unsigned char* mask = h->path_mask + nu * h->point_effector[k];
    for (int i = 0; i < nu; i++) {
      if (!mask[i]) continue;
      const double* a = h->axis_world + 3 * i;
      const double* q = h->xanchor + 3 * h->dof_joint[i];
      double rx = p[0] - q[0], ry = p[1] - q[1], rz = p[2] - q[2];
      G[i][3 * k] = a[1] * rz - a[2] * ry; /* a x (p - q) */
      G[i][3 * k + 1] = a[2] * rx - a[0] * rz;
      G[i][3 * k + 2] = a[0] * ry - a[1] * rx;
    }
    double rx = p[0] - com[0], ry = p[1] - com[1], rz = p[2] - com[2];
    for (int row = 0; row < 6; row++) A[row][3 * k] = A[row][3 * k + 1] = A[row][3 * k + 2] = 0.0;
    A[0][3 * k] = A[1][3 * k + 1] = A[2][3 * k + 2] = 1.0;
    A[3][3 * k + 1] = -rz;
    A[3][3 * k + 2] = ry;
    A[4][3 * k] = rz;
    A[4][3 * k + 2] = -rx;
    A[5][3 * k] = -ry;
    A[5][3 * k + 1] = rx;
  }
  const double* ww = h->wrench_weights;
  const double* b = h->wrench;
  double alpha = h->effort_weight;
  /* H = alpha G^T diag(w) G + A^T diag(ww) A + diag(rho / w_k); r = alpha G^T diag(w) tau_g + A^T diag(ww) b.
   * G is sparse (a DOF moves only the points whose support path holds it): each DOF adds its
   * outer product over its nonzero columns only. */
  for (int u = 0; u < n; u++) {
    for (int v = 0; v <= u; v++) {
      double s = 0.0;
      for (int row = 0; row < 6; row++) s += ww[row] * A[row][u] * A[row][v];
      if (u == v) s += h->regularisation / h->weights[u / 3];
      H[u * n + v] = s;
    }
    double s = 0.0;
    for (int row = 0; row < 6; row++) s += ww[row] * A[row][u] * b[row];
    r[u] = s;
  }
  for (int i = 0; i < nu; i++) {
    int pk[WC_MAX_VARS / 3], mp = 0; /* the points whose support path holds DOF i */
    for (int k = 0; k < np; k++)
      if (h->path_mask[nu * h->point_effector[k] + i]) pk[mp++] = k;
    if (!mp) continue;
    double wi = alpha * w[i], gt = wi * h->feedforward[i]; /* feedforward = tau_g here */
    const double* Gi = G[i];
    for (int a = 0; a < mp; a++) {
      int ua = 3 * pk[a];
      for (int da = 0; da < 3; da++) {
        int u = ua + da;
        double gu = wi * Gi[u];
        r[u] += gt * Gi[u];
        double* Hu = H + u * n; /* the lower triangle of row u: the earlier points' columns, then this point's */
        for (int c = 0; c < a; c++) {
          int v = 3 * pk[c];
          Hu[v] += gu * Gi[v];
          Hu[v + 1] += gu * Gi[v + 1];
          Hu[v + 2] += gu * Gi[v + 2];
        }
        for (int dc = 0; dc <= da; dc++) Hu[ua + dc] += gu * Gi[ua + dc];
      }
    }
  }
  for (int u = 0; u < n; u++)
    for (int v = 0; v < u; v++) H[v * n + u] = H[u * n + v];
  for (int j = 0; j < n; j++) {
    double s = H[j * n + j];
    for (int k = 0; k < j; k++) s -= L[j * n + k] * L[j * n + k];
    L[j * n + j] = sqrt(s);
    for (int i = j + 1; i < n; i++) {
      double t = H[i * n + j];
      for (int k = 0; k < j; k++) t -= L[i * n + k] * L[j * n + k];
      L[i * n + j] = t / L[j * n + j];
    }
  }
  chol_solve(L, n, r, f, 0);
  R.n = n;
  R.nrows = 0;
  for (int j = 0; j < h->nrows; j++) add_row(&R, h, L, h->row_effector[j], h->row_dir + 3 * j, h->row_bound[j]);
  double tol = WC_TOLERANCE_BW * h->weight_n;
  double f0[WC_MAX_VARS];
  for (int v = 0; v < n; v++) f0[v] = f[v];
  R.nact = 0;
  for (int round = 0; round <= WC_MAX_CUTS; round++) {
    active_set(&R, f0, f, tol, &h->sweeps);
    if (round == WC_MAX_CUTS) break;
    int added = 0;
    for (int e = 0; e < WC_MAX_EFFECTORS; e++) {
      double cap = h->caps[e];
      if (!isfinite(cap)) continue;
      double t[3] = {0.0, 0.0, 0.0};
      for (int k = 0; k < np; k++)
        if (h->point_effector[k] == e) {
          t[0] += f[3 * k];
          t[1] += f[3 * k + 1];
          t[2] += f[3 * k + 2];
        }
      double mag = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
      if (mag > cap * (1.0 + WC_CUT_TOLERANCE)) {
        double dir[3] = {t[0] / mag, t[1] / mag, t[2] / mag};
        add_row(&R, h, L, e, dir, cap);
        added = 1;
      }
    }
    if (!added) break;
  }
  for (int k = 0; k < np; k++) {
    const double* p = h->points + 3 * k;
    int e = h->point_effector[k];
    double* out = h->point_force + 3 * k;
    out[0] = f[3 * k];
    out[1] = f[3 * k + 1];
    out[2] = f[3 * k + 2];
    h->grip_force[3 * e] += out[0];
    h->grip_force[3 * e + 1] += out[1];
    h->grip_force[3 * e + 2] += out[2];
    point_force(h, p, out, -1.0, h->path_mask + nu * e); /* the reaction, through the support path */
  }
}

/* The strength bound of one touch force, given its chain torques tau (touch_wall.strength_scale):
 *   s = clip(min_{j: |tau_j| > 1e-12} (f tau_max,j - sign(tau_j) o_j) / |tau_j|, 0, 1),
 * o_j = bias_velocity_j v_j the joint's damping torque (in Reached the PD follows the limb). */
static double touch_scale(const wc_hot* h, const double* tau, const unsigned char* mask) {
  double s = INFINITY;
  for (int i = 0; i < h->nu; i++) {
    if (!mask[i]) continue;
    double mag = fabs(tau[i]);
    if (!(mag > 1e-12)) continue;
    double other = h->bias_velocity[i] * h->actuator_velocity[i];
    double room = h->touch_fraction * h->limit[i] - (tau[i] > 0.0 ? other : -other);
    double r = room / mag;
    if (r < s) s = r;
  }
  if (s == INFINITY) return 1.0;
  return fmin(1.0, fmax(0.0, s));
}

/* Eq. 3 at effector e: F = kp (p_w - p) - kd v, p_w the projection of the site p on the wall face x = 0
 * (clamped to its extent), v the site's linear velocity (mj_objectVelocity: cvel's linear part moved
 * from the subtree COM c to p, v = v_c - (p - c) x w). An effector with a target point p* (a route's hold)
 * goes there instead: g = p* - p, plus standoff_m n while g's part along the face is longer than
 * approach_m (it comes onto the hold from the front), F = kp g - kd v. */
static void touch_force(const wc_hot* h, int e, double* p, double* f) {
  const double* x = h->site_xpos + 3 * h->effector_site[e];
  const double* cv = h->cvel + 6 * h->effector_body[e];
  const double* c = h->subtree_com + 3 * h->effector_root[e];
  p[0] = x[0];
  p[1] = x[1];
  p[2] = x[2];
  double dx = p[0] - c[0], dy = p[1] - c[1], dz = p[2] - c[2];
  double v[3] = {cv[3] - (dy * cv[2] - dz * cv[1]), cv[4] - (dz * cv[0] - dx * cv[2]), cv[5] - (dx * cv[1] - dy * cv[0])};
  double kp = h->touch_kp[e], kd = h->touch_kd[e];
  if (h->target_given[e]) {
    const double *t = h->target_point + 3 * e, *n = h->target_normal + 3 * e;
    double g[3] = {t[0] - p[0], t[1] - p[1], t[2] - p[2]};
    double gn = g[0] * n[0] + g[1] * n[1] + g[2] * n[2];
    double a0 = g[0] - gn * n[0], a1 = g[1] - gn * n[1], a2 = g[2] - gn * n[2];
    if (a0 * a0 + a1 * a1 + a2 * a2 > h->approach_m * h->approach_m)
      for (int i = 0; i < 3; i++) g[i] += h->standoff_m * n[i];
    for (int i = 0; i < 3; i++) f[i] = kp * g[i] - kd * v[i];
    return;
  }
  double target[3] = {0.0, fmin(fmax(p[1], h->y_min), h->y_max), fmin(fmax(p[2], h->z_min), h->z_max)};
  for (int i = 0; i < 3; i++) f[i] = kp * (target[i] - p[i]) - kd * v[i];
}

void wc_touch(wc_hot* h) {
  double tau[WC_MAX_NU];
  for (int k = 0; k < h->ntouch; k++) {
    const unsigned char* mask = h->touch_mask + h->nu * k;
    double* p = h->touch_points + 3 * k;
    double* f = h->touch_forces + 3 * k;
    touch_force(h, h->touch_effector[k], p, f);
    for (int i = 0; i < h->nu; i++) {
      if (!mask[i]) continue;
      tau[i] = axis_moment(h, i, p, f); /* J^T F on the chain */
    }
    double s = h->touch_bounded ? touch_scale(h, tau, mask) : 1.0;
    h->touch_scale[k] = s;
    f[0] *= s;
    f[1] *= s;
    f[2] *= s;
    for (int i = 0; i < h->nu; i++)
      if (mask[i]) h->feedforward[i] += s * tau[i];
  }
}

/* res such that qb * quat(res) = qa (MuJoCo's mju_subQuat). */
static void sub_quat(double res[3], const double* qa, const double* qb) {
  /* d = conj(qb) * qa */
  double w = qb[0] * qa[0] + qb[1] * qa[1] + qb[2] * qa[2] + qb[3] * qa[3];
  double x = qb[0] * qa[1] - qb[1] * qa[0] - qb[2] * qa[3] + qb[3] * qa[2];
  double y = qb[0] * qa[2] + qb[1] * qa[3] - qb[2] * qa[0] - qb[3] * qa[1];
  double z = qb[0] * qa[3] - qb[1] * qa[2] + qb[2] * qa[1] - qb[3] * qa[0];
  double s = sqrt(x * x + y * y + z * z);
  if (s < 1e-15) {
    res[0] = res[1] = res[2] = 0.0;
    return;
  }
  double angle = 2.0 * atan2(s, w);
  if (angle > M_PI) angle -= 2.0 * M_PI;
  double k = angle / s;
  res[0] = x * k;
  res[1] = y * k;
  res[2] = z * k;
}

void wc_compose(wc_hot* h) {
  double spring[WC_MAX_NU];
  for (int i = 0; i < h->nu; i++) spring[i] = (h->angle[i] - h->actuator_length[i]) * h->angle_mask[i];
  for (int b = 0; b < h->nball; b++) {
    if (!h->ball_active[b]) continue;
    double e[3];
    sub_quat(e, h->target_quat + 4 * b, h->qpos + h->ball_qadr[b]);
    for (int k = 0; k < 3; k++) {
      const double* g = h->ball_gear + 9 * b + 3 * k;
      spring[h->ball_acts[3 * b + k]] += g[0] * e[0] + g[1] * e[1] + g[2] * e[2];
    }
  }
  for (int i = 0; i < h->nu; i++) {
    double s = spring[i], m = h->spring_max[i];
    if (s > m) s = m;
    if (s < -m) s = -m;
    /* bounded damping: the actuator's -kd v is carried back beyond +-damping_max */
    double dm = h->damping_max[i], excess = 0.0;
    if (dm < INFINITY) {
      double v = 0.0;
      for (int k = 0; k < h->nv; k++) v += h->velocity_map[i * h->nv + k] * h->qvel[k];
      double d = -h->bias_velocity[i] * v;
      if (d > dm) excess = d - dm;
      if (d < -dm) excess = d + dm;
    }
    h->ctrl[i] = h->actuator_length[i] + h->feedforward[i] * h->inv_kp[i] + s + excess * h->inv_kp[i];
  }
}

/* d = max over parts of 2 acos |<q_p^-1 q_b, desired_b>| = 2 acos |<q_b, q_p desired_b>|. */
static void pose_metric(wc_hot* h, int m) {
  {
    const double* qp = h->xquat + 4 * h->pose_parent[m];
    double smallest = 1.0;
    for (int b = 0; b < 3; b++) {
      const double* d = h->pose_desired + 12 * m + 4 * b;
      const double* qb = h->xquat + 4 * h->pose_parts[3 * m + b];
      /* r = qp * d */
      double rw = qp[0] * d[0] - qp[1] * d[1] - qp[2] * d[2] - qp[3] * d[3];
      double rx = qp[0] * d[1] + qp[1] * d[0] + qp[2] * d[3] - qp[3] * d[2];
      double ry = qp[0] * d[2] - qp[1] * d[3] + qp[2] * d[0] + qp[3] * d[1];
      double rz = qp[0] * d[3] + qp[1] * d[2] - qp[2] * d[1] + qp[3] * d[0];
      double dot = fabs(qb[0] * rw + qb[1] * rx + qb[2] * ry + qb[3] * rz);
      if (dot < smallest) smallest = dot;
    }
    h->pose_out[m] = 2.0 * acos(smallest);
  }
}

void wc_pose_metrics(wc_hot* h) {
  for (int m = 0; m < h->npose; m++) pose_metric(h, m);
}

/* The whole tick: frames, gravity, wrench, support, touch, controls. */
void wc_tick(wc_hot* h) {
  wc_frames(h);
  wc_gravity(h);
  wc_wrench(h);
  if (h->distribution)
    wc_distribute(h);
  else
    wc_support(h);
  wc_touch(h);
  wc_compose(h);
}

/* Effort of one control tick (simulation/effort.py; oracle tests/oracles/effort.py):
 *   rms_sum += sqrt(sum_i (f_i / limit_i)^2 / nu),   work += sum_i max(0, f_i v_i) dt */
typedef struct {
  int nu;
  const double* force;     /* live actuator_force */
  const double* velocity;  /* live actuator_velocity */
  const double* inv_limit; /* nu */
  double dt;
  double rms_sum;
  double work;
  long ticks;
} wc_effort;

void wc_effort_update(wc_effort* e) {
  double s = 0.0, w = 0.0;
  for (int i = 0; i < e->nu; i++) {
    double r = e->force[i] * e->inv_limit[i];
    double p = e->force[i] * e->velocity[i];
    s += r * r;
    if (p > 0.0) w += p;
  }
  e->rms_sum += sqrt(s / e->nu);
  e->work += w * e->dt;
  e->ticks += 1;
}

/* One limb's ramp of PD targets at profile value s (control/move_ramp.py; oracle
 * tests/oracles/move_ramp.py): hinges  angle_j = q0_j + s (q1_j - q0_j);
 * balls   quat_b = (sin((1 - s) th) qa + sin(s th) qb) / sin th   (slerp; th = 0: normalised blend). */
typedef struct {
  int nhinge;
  int nball;
  const int* hinges;   /* nhinge: actuators */
  const double* start; /* nhinge */
  const double* span;  /* nhinge: goal - start */
  const int* balls;    /* nball: rows of angle's PdTargets.quat */
  const double* qa;    /* nball x 4: start quaternions */
  const double* qb;    /* nball x 4: goals, on the start's hemisphere */
  const double* th;    /* nball: angle between them (0: nearly the same orientation) */
  const double* sin_th;/* nball */
  double* angle;       /* PdTargets.angle (nu) */
  double* quat;        /* PdTargets.quat (nball of the body x 4) */
  double t0;           /* s: when the ramp began */
  double length;       /* s */
  int profile;         /* WC_MINIMUM_JERK or WC_LINEAR */
} wc_ramp;

#define WC_MINIMUM_JERK 0 /* s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 */
#define WC_LINEAR 1       /* s(tau) = tau */

static double minimum_jerk(double tau) { return tau * tau * tau * (10.0 + tau * (6.0 * tau - 15.0)); }

void wc_ramp_advance(const wc_ramp* r, double s) {
  for (int j = 0; j < r->nhinge; j++) r->angle[r->hinges[j]] = r->start[j] + s * r->span[j];
  for (int b = 0; b < r->nball; b++) {
    const double* qa = r->qa + 4 * b;
    const double* qb = r->qb + 4 * b;
    double* out = r->quat + 4 * r->balls[b];
    double q[4];
    if (r->th[b] == 0.0) {
      for (int k = 0; k < 4; k++) q[k] = qa[k] + s * (qb[k] - qa[k]);
      double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      for (int k = 0; k < 4; k++) out[k] = q[k] / n;
    } else {
      double wa = sin((1.0 - s) * r->th[b]), wb = sin(s * r->th[b]);
      for (int k = 0; k < 4; k++) out[k] = (wa * qa[k] + wb * qb[k]) / r->sin_th[b];
    }
  }
}

/* The ramp at time t: tau = clip((t - t0) / length, 0, 1), targets at s(tau); returns whether it has arrived. */
int wc_ramp_at(const wc_ramp* r, double t) {
  double tau = (t - r->t0) / r->length;
  tau = tau < 0.0 ? 0.0 : tau;
  tau = tau > 1.0 ? 1.0 : tau;
  wc_ramp_advance(r, r->profile == WC_LINEAR ? tau : minimum_jerk(tau));
  return tau >= 1.0;
}

/* Grip-force meter of one control tick (simulation/grip_forces.py; oracle tests/oracles/grip_forces.py,
 * decoding): F_e = sum of the effector's equality rows' efc_force (three per connect; MuJoCo puts the equality
 * rows first, and efc_id names each row's equality), |F_e|, its peak, and the peak of its moving sum over the
 * last `window` ticks (a ring buffer). */
typedef struct {
  int neff;
  int window;
  const int* eq_effector;  /* neq: the effector each grip equality belongs to, or -1 */
  double* ring;            /* window x neff */
  double* sum;             /* neff: sum of the ring's rows */
  double* peak;            /* neff: peak |F_e|, N */
  double* peak_average;    /* neff: peak of sum / window once a whole window has passed, N */
  int slot;
  long ticks;
} wc_grip_meter;

void wc_grip_meter_update(wc_grip_meter* g, const mjData* d) {
  double f[3 * WC_MAX_EFFECTORS] = {0.0};
  for (int r = 0; r + 2 < d->ne; r += 3) {
    int e = g->eq_effector[d->efc_id[r]];
    if (e < 0) continue;
    for (int j = 0; j < 3; j++) f[3 * e + j] += d->efc_force[r + j];
  }
  double* old = g->ring + g->neff * g->slot;
  g->slot = (g->slot + 1) % g->window;
  g->ticks += 1;
  int full = g->ticks >= g->window;
  for (int i = 0; i < g->neff; i++) {
    const double* fi = f + 3 * i;
    double v = sqrt(fi[0] * fi[0] + fi[1] * fi[1] + fi[2] * fi[2]);
    if (v > g->peak[i]) g->peak[i] = v;
    g->sum[i] += v - old[i];
    old[i] = v;
    if (full && g->sum[i] > g->peak_average[i] * g->window) g->peak_average[i] = g->sum[i] / g->window;
  }
}

/* The part of a control tick that runs at every tick (control/hotpath.py HotPath.control_tick): each
 * limb's ramp of PD targets, the release ramp's caps (control/effort_shaping.py), then wc_tick. A ramp that
 * arrives is dropped (its slot set to NULL). The release ramp of a grip about to let go caps the effort
 * solve's force on it at  min(cap, F0 (1 - s((t - t0) / max(t1 - t0, 1e-9))))  with s the minimum-jerk
 * profile of tau clipped to 1. */
typedef void (*wc_mj_fn)(const mjModel* m, mjData* d);

typedef struct {
  const mjModel* model;
  mjData* data;
  wc_mj_fn subtree_vel;      /* mj_subtreeVel */
  wc_hot* hot;
  wc_ramp** ramp;            /* WC_MAX_EFFECTORS: each limb's ramp, or NULL */
  int nrelease;
  const int* release_effector;
  const double* release_t0;  /* s */
  const double* release_t1;  /* s: when the grip lets go */
  const double* release_f0;  /* N: the force asked of it when the ramp began */
  const double* release_cap; /* N: its human cap */
  int nclose;                /* grips closing onto their holds (control/grip_closing.py), one entry a grip site: */
  const int* close_site;     /*   its world site (the anchor of the grip's connect) */
  const double* close_from;  /*   3 per entry: where the grip formed (world, m) */
  const double* close_to;    /*   3 per entry: where the effector touches its hold (world, m) */
  const double* close_t0;    /*   s */
  const double* close_t1;    /*   s */
} wc_control;

void wc_control_tick(wc_control* c, int com_velocity_fresh) {
  double t = c->data->time;
  for (int k = 0; k < c->nclose; k++) { /* a closing grip's anchor: from -> to along the minimum-jerk profile */
    double span = c->close_t1[k] - c->close_t0[k];
    double tau = (t - c->close_t0[k]) / (span > 1e-9 ? span : 1e-9);
    tau = tau < 0.0 ? 0.0 : (tau < 1.0 ? tau : 1.0);
    double s = minimum_jerk(tau);
    mjtNum* anchor = ((mjModel*)c->model)->site_pos + 3 * c->close_site[k];
    const double *a = c->close_from + 3 * k, *b = c->close_to + 3 * k;
    for (int x = 0; x < 3; x++) anchor[x] = a[x] + s * (b[x] - a[x]);
  }
  for (int i = 0; i < WC_MAX_EFFECTORS; i++)
    if (c->ramp[i] && wc_ramp_at(c->ramp[i], t)) c->ramp[i] = NULL;
  for (int k = 0; k < c->nrelease; k++) {
    double span = c->release_t1[k] - c->release_t0[k];
    double tau = (t - c->release_t0[k]) / (span > 1e-9 ? span : 1e-9);
    tau = tau < 1.0 ? tau : 1.0;
    double f = c->release_f0[k] * (1.0 - minimum_jerk(tau));
    double cap = c->release_cap[k];
    c->hot->caps[c->release_effector[k]] = f < cap ? f : cap;
  }
  if (c->hot->npoints && !com_velocity_fresh) c->subtree_vel(c->model, c->data); /* the posture term's COM velocity */
  wc_tick(c->hot);
}

/* Per-tick measurements of a run (simulation/metrics.py ClimbMetrics.update): the centre of mass height,
 * its highest so far, a fall (the COM more than fall_drop below its highest), and each actuator's peak |force|. */
typedef struct {
  int nu;
  const double* com;            /* the root's subtree_com (live): z at [2] */
  const double* actuator_force; /* live */
  double* peak_torque;          /* nu */
  double fall_drop_m;
  double com_z;
  double max_com_z;
  int fell;
  double fall_time_s;
  /* the samples at the recording rate (wc_metrics_sample) */
  const double* saturation;     /* nu: |force| at or above it counts as saturated */
  long* saturated_samples;      /* nu */
  long samples;
  int wall_geom;
  int torso_body;
  double max_wall_penetration_m;
  double max_torso_yaw_deg;
  double max_torso_roll_deg;
} wc_metrics;

/* One sample at the recording rate (ClimbMetrics.sample): torque saturation, the deepest penetration of the
 * wall, the torso's yaw (forward axis turned away from +x, the wall) and roll (lateral axis out of the horizontal). */
void wc_metrics_sample(wc_metrics* s, const mjData* d) {
  s->samples++;
  for (int i = 0; i < s->nu; i++)
    if (fabs(s->actuator_force[i]) >= s->saturation[i]) s->saturated_samples[i]++;
  int any = 0;
  double dist = 0.0;
  for (int c = 0; c < d->ncon; c++) {
    const mjContact* con = d->contact + c;
    if (con->geom[0] != s->wall_geom && con->geom[1] != s->wall_geom) continue;
    if (!any || con->dist < dist) dist = con->dist;
    any = 1;
  }
  if (any && -dist > s->max_wall_penetration_m) s->max_wall_penetration_m = -dist;
  const double* R = d->xmat + 9 * s->torso_body; /* row-major: R[0], R[3], R[6] is the torso's x axis */
  double yaw = atan2(fabs(R[3]), R[0]) * (180.0 / M_PI);
  double r7 = fabs(R[7]);
  double roll = asin(r7 < 1.0 ? r7 : 1.0) * (180.0 / M_PI);
  if (yaw > s->max_torso_yaw_deg) s->max_torso_yaw_deg = yaw;
  if (roll > s->max_torso_roll_deg) s->max_torso_roll_deg = roll;
}

void wc_metrics_update(wc_metrics* s, double t) {
  double z = s->com[2];
  s->com_z = z;
  if (z > s->max_com_z) s->max_com_z = z;
  if (!s->fell && z < s->max_com_z - s->fall_drop_m) {
    s->fell = 1;
    s->fall_time_s = t;
  }
  for (int i = 0; i < s->nu; i++) {
    double f = fabs(s->actuator_force[i]);
    if (f > s->peak_torque[i]) s->peak_torque[i] = f;
  }
}

/* Grip strength's judge (control/grip_strength.py, control/grip_load.py): each effector's load and how far
 * it is from what its hold carries. The load F is the grip's constraint force (the effector's connect rows
 * of efc_force, summed over its gripping points: equality rows come first, three per connect) plus the wall's
 * contact force on the effector's geom (mj_contactForce, turned into world coordinates by the contact frame).
 * With the face's outward normal n and up axis u, F_n = F.n, F_t = F - F_n n, F_u = F.u:
 *   hand:  excess = sqrt(|F_t|^2 + max(0, -F_n)^2) - P - mu max(0, F_n)                (> 0: over its limit)
 *   foot:  excess = -F_n - mu max(0, F_u) - eps                                          (> 0: pulled off)
 *          slip = max(-F_u - mu max(0, F_n), |F_y| - mu (max(0, F_n) + max(0, F_u))) - eps (> 0: it slides)
 * Only holding effectors with a limit (`judged`) are rated; the others get excess = slip = -inf. Returns
 * whether any rated effector is over (excess > 0 or slip > 0): the stepping loop then hands the tick to
 * Python, whose grip strength times the over-load. */
typedef void (*wc_contact_force_fn)(const mjModel* m, const mjData* d, int id, mjtNum* result);

typedef struct {
  const mjModel* model;
  wc_contact_force_fn contact_force; /* mj_contactForce */
  int neff;
  const int* eq_effector;      /* neq: the effector of each grip equality (-1: none) */
  const int* eq_point;         /* neq: its gripping point (a hand's 0; a foot's toe 0, heel 1) */
  const int* effector_geom;    /* neff */
  int wall_geom;
  const unsigned char* holding; /* neff: the controller's holding pattern */
  const int* is_hand;          /* neff */
  int* judged;                 /* neff: 1 where the hold policy gives a limit (set by Python) */
  double* pull_n;              /* neff: a hand's pull limit, N */
  double* friction;            /* neff */
  const double* normal;        /* 3: the face's outward normal */
  const double* up;            /* 3: up the face */
  double tolerance_n;          /* a foot's eps */
  double* grip_n;              /* neff x 3 out: grip constraint force, N, world */
  double* point_n;             /* neff x 2 x 3 out: at each gripping point */
  double* contact_n;           /* neff x 3 out: wall contact force, N, world */
  double* excess;              /* neff out */
  double* slip;                /* neff out */
  /* the over-load clocks (GripStrength.over_s): how long each grip has been over its limit without a break */
  double* over_s;              /* neff */
  double* max_overload_s;      /* neff */
  const double* limit_s;       /* neff: a hand's break time, a foot's */
} wc_grip_limits;

void wc_grip_load(wc_grip_limits* g, const mjData* d) {
  memset(g->grip_n, 0, sizeof(double) * 3 * g->neff);
  memset(g->point_n, 0, sizeof(double) * 6 * g->neff);
  memset(g->contact_n, 0, sizeof(double) * 3 * g->neff);
  for (int r = 0; r + 2 < d->ne; r += 3) {
    int eq = d->efc_id[r], e = g->eq_effector[eq];
    if (e < 0) continue;
    double* p = g->point_n + 6 * e + 3 * g->eq_point[eq];
    for (int j = 0; j < 3; j++) {
      g->grip_n[3 * e + j] += d->efc_force[r + j];
      p[j] = d->efc_force[r + j];
    }
  }
  int w = g->wall_geom;
  for (int c = 0; c < d->ncon; c++) {
    const mjContact* con = d->contact + c;
    int g1 = con->geom[0], g2 = con->geom[1];
    if (g1 != w && g2 != w) continue;
    int other = g1 + g2 - w, e = -1;
    for (int k = 0; k < g->neff; k++)
      if (g->effector_geom[k] == other) e = k;
    if (e < 0) continue;
    mjtNum f6[6];
    g->contact_force(g->model, d, c, f6);
    double sign = g2 != w ? 1.0 : -1.0; /* f6 is geom1's force on geom2 */
    for (int j = 0; j < 3; j++) {
      double world = con->frame[j] * f6[0] + con->frame[3 + j] * f6[1] + con->frame[6 + j] * f6[2];
      g->contact_n[3 * e + j] += sign * world;
    }
  }
}

int wc_grip_judge(wc_grip_limits* g, const mjData* d) {
  wc_grip_load(g, d);
  const double *n = g->normal, *u = g->up;
  int over = 0;
  for (int e = 0; e < g->neff; e++) {
    g->excess[e] = g->slip[e] = -INFINITY;
    if (!g->holding[e] || !g->judged[e]) continue;
    double f[3];
    for (int j = 0; j < 3; j++) f[j] = g->grip_n[3 * e + j] + g->contact_n[3 * e + j];
    double fn = f[0] * n[0] + f[1] * n[1] + f[2] * n[2];
    double mu = g->friction[e];
    if (g->is_hand[e]) {
      double t0 = f[0] - fn * n[0], t1 = f[1] - fn * n[1], t2 = f[2] - fn * n[2];
      double pull = fn < 0.0 ? -fn : 0.0;
      double load = sqrt(t0 * t0 + t1 * t1 + t2 * t2 + pull * pull);
      g->excess[e] = load - g->pull_n[e] - mu * (fn > 0.0 ? fn : 0.0);
    } else {
      double fu = f[0] * u[0] + f[1] * u[1] + f[2] * u[2];
      double face = fn > 0.0 ? fn : 0.0, ledge = fu > 0.0 ? fu : 0.0;
      double slide_down = -fu - mu * face, slide_side = fabs(f[1]) - mu * (face + ledge);
      g->excess[e] = -fn - mu * ledge - g->tolerance_n;
      g->slip[e] = (slide_down > slide_side ? slide_down : slide_side) - g->tolerance_n;
    }
    over |= g->excess[e] > 0.0 || g->slip[e] > 0.0;
  }
  return over;
}

/* The over-load clocks over one tick of dt seconds, after wc_grip_judge (GripStrength.judge): a rated grip
 * over its limit counts on (over_s += dt, its longest stretch kept in max_overload_s); one within it has its
 * clock set to zero; the others' clocks stay. With `apply` it does so and returns the grips whose clock has
 * passed their limit_s (a bit each: Python's grip strength breaks them, or lets a sliding foot settle). Without,
 * it changes nothing and returns 1 where a tick would have something for Python: a clock that would start,
 * stop (the grip's firmness changes) or pass its limit (the stepping loop then hands the tick to Python). */
int wc_grip_clock(wc_grip_limits* g, double dt, int apply) {
  int due = 0;
  for (int e = 0; e < g->neff; e++) {
    if (!g->holding[e] || !g->judged[e]) continue;
    int over = g->excess[e] > 0.0 || g->slip[e] > 0.0;
    if (!apply) {
      if (over ? g->over_s[e] == 0.0 || g->over_s[e] + dt > g->limit_s[e] : g->over_s[e] != 0.0) return 1;
      continue;
    }
    if (!over) {
      g->over_s[e] = 0.0;
      continue;
    }
    g->over_s[e] += dt;
    if (g->over_s[e] > g->max_overload_s[e]) g->max_overload_s[e] = g->over_s[e];
    if (g->over_s[e] > g->limit_s[e]) due |= 1 << e;
  }
  return due;
}

/* A route's grip-force windows (control/grip_windows.py): every control tick, each effector's |F_e| (the
 * judge's grip force, 0 while it does not hold) goes into a ring of `window` ticks with its bound (a hand's
 * hold's pull, a foot's bound, inf: none); an effector that has held for a whole window gives the window's
 * mean, which raises its peak and its peak over the window's smallest bound (a bound of 0: not rated) and is
 * appended to `means` (with its effector) for the percentiles, which Python drains. */
typedef struct {
  int neff;
  int window;                  /* ticks */
  const double* grip_n;        /* neff x 3: the judge's grip force (wc_grip_limits.grip_n) */
  const unsigned char* holding;/* neff */
  const double* bound_n;       /* neff: each effector's bound now (set by Python with the grips) */
  double* ring;                /* window x neff */
  double* ring_bound;          /* window x neff */
  long* held_ticks;            /* neff */
  int at;
  double* peak_n;              /* neff */
  double* peak_ratio;          /* neff */
  int capacity;
  int nmeans;
  double* means;               /* capacity */
  int* mean_effector;          /* capacity */
} wc_grip_windows;

void wc_grip_windows_update(wc_grip_windows* w) {
  int n = w->neff, k = w->window;
  double* row = w->ring + n * w->at;
  double* row_bound = w->ring_bound + n * w->at;
  for (int e = 0; e < n; e++) {
    const double* g = w->grip_n + 3 * e;
    row[e] = w->holding[e] ? sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]) : 0.0;
    row_bound[e] = w->bound_n[e];
    w->held_ticks[e] = w->holding[e] ? w->held_ticks[e] + 1 : 0;
  }
  w->at = (w->at + 1) % k;
  for (int e = 0; e < n; e++) {
    if (w->held_ticks[e] < k) continue;
    double sum = 0.0, bound = INFINITY;
    for (int r = 0; r < k; r++) {
      sum += w->ring[n * r + e];
      if (w->ring_bound[n * r + e] < bound) bound = w->ring_bound[n * r + e];
    }
    double mean = sum / k, ratio = bound > 0.0 ? mean / bound : 0.0;
    if (mean > w->peak_n[e]) w->peak_n[e] = mean;
    if (ratio > w->peak_ratio[e]) w->peak_ratio[e] = ratio;
    if (w->nmeans < w->capacity) {
      w->means[w->nmeans] = mean;
      w->mean_effector[w->nmeans++] = e;
    }
  }
}

/* A route's one-sided feet (control/route_support.py): the holding pattern (a bit per effector) the
 * least-norm split uses this tick. Starting from `holding`, at most twice: split the desired wrench b over
 * the pattern's gripping points (wc_least_norm; b from wc_wrench after mj_subtreeVel, computed once); drop
 * each foot whose total force would pull it off its ledge, -F_n - mu max(0, F_u) > tolerance_n; stop when
 * none would, or when one effector (or none) would be left. The layouts of `holding` less any of its feet
 * are in the slots indexed by their pattern (npoints 0: none). `pulled` counts this call's drops;
 * wc_one_sided_commit adds them to `dropped_ticks`. */
#define WC_KEYS 16
#define WC_LAYOUT_POINTS 8

typedef struct {
  int neff;
  const int* is_foot;          /* neff */
  const double* normal;        /* 3 */
  const double* up;            /* 3 */
  const double* friction;      /* neff: each effector's hold friction */
  double tolerance_n;
  const int* npoints;          /* WC_KEYS */
  const double* points;        /* WC_KEYS x 8 x 3 */
  const double* weights;       /* WC_KEYS x 8 */
  const int* point_effector;   /* WC_KEYS x 8 */
  const double* centroid;      /* WC_KEYS x 3 */
  const double* inverse;       /* WC_KEYS x 6 */
  const double* sum_weights;   /* WC_KEYS */
  int* pulled;                 /* neff, out: this call's drops */
  long* dropped_ticks;         /* neff */
  int wrench_fresh;            /* out: b (and the COM velocity) was computed */
} wc_one_sided;

static int bits(int key) {
  int n = 0;
  for (; key; key >>= 1) n += key & 1;
  return n;
}

int wc_one_sided_key(wc_one_sided* o, wc_control* c, int holding) {
  wc_hot* h = c->hot;
  int key = holding;
  o->wrench_fresh = 0;
  for (int e = 0; e < o->neff; e++) o->pulled[e] = 0;
  for (int round = 0; round < 2; round++) {
    if (bits(key) <= 1) return key;
    int np = o->npoints[key];
    if (np == 0) return key;
    if (!o->wrench_fresh) {
      c->subtree_vel(c->model, c->data);
      wc_wrench(h);
      o->wrench_fresh = 1;
    }
    double f[3 * WC_LAYOUT_POINTS];
    wc_least_norm(np, o->points + 3 * WC_LAYOUT_POINTS * key, o->weights + WC_LAYOUT_POINTS * key,
                  o->centroid + 3 * key, o->inverse + 6 * key, o->sum_weights[key], h->subtree_com + 3 * h->root_body,
                  h->wrench, f);
    double fn[WC_MAX_EFFECTORS] = {0.0}, fu[WC_MAX_EFFECTORS] = {0.0};
    const int* pe = o->point_effector + WC_LAYOUT_POINTS * key;
    const double *n = o->normal, *u = o->up;
    for (int k = 0; k < np; k++) {
      const double* fk = f + 3 * k;
      fn[pe[k]] += fk[0] * n[0] + fk[1] * n[1] + fk[2] * n[2];
      fu[pe[k]] += fk[0] * u[0] + fk[1] * u[1] + fk[2] * u[2];
    }
    int pulling = 0;
    for (int e = 0; e < o->neff; e++) {
      if (!(key >> e & 1) || !o->is_foot[e]) continue;
      double ledge = o->friction[e] * (fu[e] > 0.0 ? fu[e] : 0.0);
      if (-fn[e] - ledge > o->tolerance_n) pulling |= 1 << e;
    }
    if (!pulling) return key;
    for (int e = 0; e < o->neff; e++) o->pulled[e] += pulling >> e & 1;
    if (!(key & ~pulling)) return key;
    key &= ~pulling;
  }
  return key;
}

void wc_one_sided_commit(wc_one_sided* o) {
  for (int e = 0; e < o->neff; e++) o->dropped_ticks[e] += o->pulled[e];
}

/* The stepping loop (simulation/stepping.py): physics and control ticks in C, until Python is needed.
 * Each tick: `substeps` mj_step calls, the divergence check, then -- unless a wake condition holds, when
 * it returns WC_WAKE with the tick's physics done and its control left to Python -- the grip-force meter,
 * wc_control_tick, the metrics and the effort meter, exactly as the Python tick does them. Wake conditions,
 * set by Python after each tick it runs: `every_tick`; the time `wake_s` (the next timer of a state machine,
 * rule or release ramp); a pose metric below its threshold; a reaching effector touching the wall. It also returns after `max_ticks` ticks (WC_DONE), on a fall (WC_FELL, after the tick), on a
 * MuJoCo instability warning or a non-finite acceleration (WC_DIVERGED) and once `budget_s` of wall time
 * has passed (WC_BUDGET, between two physics steps, even inside a tick's period, so that Python's signal
 * handlers and edits run promptly whatever the step). */
#define WC_DONE 0
#define WC_WAKE 1
#define WC_DIVERGED 2
#define WC_BUDGET 3
#define WC_FELL 4
#define WC_RECORD 5
#define WC_CLOCK_EVERY 8 /* ticks between two looks at the clock (within a period: every step) */

typedef struct {
  const mjModel* model;
  mjData* data;
  wc_mj_fn step;            /* mj_step */
  wc_control* control;
  wc_grip_meter* grip;
  wc_metrics* metrics;
  wc_effort* effort;
  int substeps;
  int steps_left;           /* physics steps still to do in this tick's period */
  long ticks;               /* control ticks completed by this loop */
  double budget_s;
  int nwarning;
  const int* warning;       /* the instability warnings (mjtWarning) */
  int every_tick;
  double wake_s;
  int nwatch;
  const int* watch_metric;  /* index into hot->pose_out */
  const double* watch_below;
  int ntouch;
  const int* touch_geom;    /* reaching effectors' geoms: wake on their contact with wall_geom */
  int wall_geom;
  wc_grip_limits* limits;   /* grip strength's judge, or NULL: wake when a grip is over its hold's limit */
  /* a route's per-tick parts (NULL / 0 without a route; control/holds.py RouteHolds) */
  wc_grip_windows* windows; /* the grip-force windows, after the judge */
  wc_one_sided* one_sided;  /* the one-sided feet: wake when the split's pattern would change */
  int holding_key;          /* the controller's holding pattern (a bit per effector) */
  int active_key;           /* the pattern the split uses now */
  int tilted;               /* a tilted wall: the support's wall distance follows the COM height z, */
  double tilt_tan;          /*   z tilt_tan + tilt_offset_m */
  double tilt_offset_m;
  int ncapture;
  const int* capture_effector; /* reaching effectors: wake once the site is within its radius of the target */
  const double* capture_radius;
  double tick_start_s;      /* out: the time at the start of the latest tick's physics (the tick before's time) */
  int record_every;         /* ticks between two samples (wc_metrics_sample after every such tick) */
  int return_at_record;     /* return WC_RECORD after each sample (a trajectory row to write, a top check due) */
  int stop_on_fall;
  int ntimer;               /* the state machines' timers, as their own condition (climbing/fsm.py timer): */
  const double* timer_at;   /*   wake at the first tick with time >= at */
  const double* timer_since; /*  and time - since >= after */
  const double* timer_after;
} wc_loop;

static double seconds_since(const struct timespec* t0) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)(t.tv_sec - t0->tv_sec) + 1e-9 * (double)(t.tv_nsec - t0->tv_nsec);
}

static int must_wake(wc_loop* L) {
  const mjData* d = L->data;
  if (L->every_tick || d->time >= L->wake_s) return 1;
  for (int k = 0; k < L->ntimer; k++)
    if (d->time >= L->timer_at[k] && d->time - L->timer_since[k] >= L->timer_after[k]) return 1;
  wc_hot* h = L->control->hot;
  for (int k = 0; k < L->nwatch; k++) {
    pose_metric(h, L->watch_metric[k]);
    if (h->pose_out[L->watch_metric[k]] < L->watch_below[k]) return 1;
  }
  if (L->limits) {
    wc_grip_judge(L->limits, d);
    if (wc_grip_clock(L->limits, d->time - L->tick_start_s, 0)) return 1;
  }
  for (int k = 0; k < L->ncapture; k++) {
    int e = L->capture_effector[k];
    if (!h->target_given[e]) continue;
    const double *x = h->site_xpos + 3 * h->effector_site[e], *t = h->target_point + 3 * e;
    double g0 = x[0] - t[0], g1 = x[1] - t[1], g2 = x[2] - t[2];
    if (sqrt(g0 * g0 + g1 * g1 + g2 * g2) <= L->capture_radius[k] + 1e-9) return 1;
  }
  if (L->tilted) h->wall_distance_m = h->subtree_com[3 * h->root_body + 2] * L->tilt_tan + L->tilt_offset_m;
  if (L->one_sided && wc_one_sided_key(L->one_sided, L->control, L->holding_key) != L->active_key) return 1;
  for (int k = 0; k < L->ntouch; k++) {
    int g = L->touch_geom[k], w = L->wall_geom;
    for (int c = 0; c < d->ncon; c++) {
      const int* pair = d->contact[c].geom;
      if ((pair[0] == w && pair[1] == g) || (pair[1] == w && pair[0] == g)) return 1;
    }
  }
  return 0;
}

int wc_run(wc_loop* L, long max_ticks) {
  struct timespec t0;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  const mjModel* m = L->model;
  mjData* d = L->data;
  long done = 0;
  for (;;) {
    if (L->steps_left == L->substeps) L->tick_start_s = d->time;
    while (L->steps_left > 0) {
      L->step(m, d);
      L->steps_left--;
      if (L->steps_left > 0 && seconds_since(&t0) > L->budget_s) return WC_BUDGET;
    }
    double qacc = 0.0;
    for (int i = 0; i < m->nv; i++) qacc += d->qacc[i];
    int unstable = !isfinite(qacc);
    for (int k = 0; k < L->nwarning; k++) unstable |= d->warning[L->warning[k]].number > 0;
    if (unstable) return WC_DIVERGED;
    if (must_wake(L)) return WC_WAKE;
    wc_grip_meter_update(L->grip, d);
    int fresh = 0;
    if (L->limits) wc_grip_clock(L->limits, d->time - L->tick_start_s, 1);
    if (L->windows) wc_grip_windows_update(L->windows);
    if (L->one_sided) {
      wc_one_sided_commit(L->one_sided);
      fresh = L->one_sided->wrench_fresh;
    }
    wc_control_tick(L->control, fresh);
    int fell = L->metrics->fell;
    wc_metrics_update(L->metrics, d->time);
    wc_effort_update(L->effort);
    L->ticks++;
    done++;
    L->steps_left = L->substeps;
    if (L->stop_on_fall && L->metrics->fell && !fell) return WC_FELL;
    if (L->ticks % L->record_every == 0) {
      wc_metrics_sample(L->metrics, d);
      if (L->return_at_record) return WC_RECORD;
    }
    if (done >= max_ticks) return WC_DONE;
    if (L->windows && L->windows->nmeans + L->windows->neff > L->windows->capacity) return WC_BUDGET; /* to drain */
    if ((L->substeps > 1 || done % WC_CLOCK_EVERY == 0) && seconds_since(&t0) > L->budget_s) return WC_BUDGET;
  }
}

/* The binding's layout table: each struct Python fills, as its size (an entry with field "") and every
 * field's offset, size and kind. control/kernel.py checks its ctypes mirrors against it, field by field, when
 * it loads this library, so a mirror that drifts from these structs stops the import with the field
 * that differs instead of corrupting data. */
typedef struct {
  const char* type;
  const char* field;
  long offset;
  long size;
  char kind; /* 'i' int, 'l' long, 'd' double, 'p' pointer; 's' for the struct's own entry */
} wc_field;

#define WC_KIND(x) _Generic((x), int: 'i', long: 'l', double: 'd', default: 'p')
#define WC_STRUCT(S) {#S, "", 0, (long)sizeof(S), 's'}
#define WC_FIELD(S, f) {#S, #f, (long)offsetof(S, f), (long)sizeof(((S*)0)->f), WC_KIND(((S*)0)->f)}

static const wc_field WC_LAYOUT[] = {
  WC_STRUCT(wc_hot),
  WC_FIELD(wc_hot, nu),
  WC_FIELD(wc_hot, nball),
  WC_FIELD(wc_hot, xmat),
  WC_FIELD(wc_hot, xanchor),
  WC_FIELD(wc_hot, subtree_com),
  WC_FIELD(wc_hot, subtree_linvel),
  WC_FIELD(wc_hot, cvel),
  WC_FIELD(wc_hot, qpos),
  WC_FIELD(wc_hot, actuator_length),
  WC_FIELD(wc_hot, ctrl),
  WC_FIELD(wc_hot, dof_body),
  WC_FIELD(wc_hot, dof_joint),
  WC_FIELD(wc_hot, dof_axis),
  WC_FIELD(wc_hot, dof_mass),
  WC_FIELD(wc_hot, inv_kp),
  WC_FIELD(wc_hot, ball_qadr),
  WC_FIELD(wc_hot, ball_acts),
  WC_FIELD(wc_hot, ball_gear),
  WC_FIELD(wc_hot, root_body),
  WC_FIELD(wc_hot, torso_body),
  WC_FIELD(wc_hot, weight_n),
  WC_FIELD(wc_hot, gravity),
  WC_FIELD(wc_hot, kx),
  WC_FIELD(wc_hot, dx),
  WC_FIELD(wc_hot, ky),
  WC_FIELD(wc_hot, dy),
  WC_FIELD(wc_hot, kr),
  WC_FIELD(wc_hot, dr),
  WC_FIELD(wc_hot, wall_distance_m),
  WC_FIELD(wc_hot, line_y_m),
  WC_FIELD(wc_hot, npoints),
  WC_FIELD(wc_hot, points),
  WC_FIELD(wc_hot, weights),
  WC_FIELD(wc_hot, point_effector),
  WC_FIELD(wc_hot, path_mask),
  WC_FIELD(wc_hot, centroid),
  WC_FIELD(wc_hot, inverse),
  WC_FIELD(wc_hot, sum_weights),
  WC_FIELD(wc_hot, ntouch),
  WC_FIELD(wc_hot, touch_points),
  WC_FIELD(wc_hot, touch_forces),
  WC_FIELD(wc_hot, touch_mask),
  WC_FIELD(wc_hot, angle),
  WC_FIELD(wc_hot, angle_mask),
  WC_FIELD(wc_hot, spring_max),
  WC_FIELD(wc_hot, target_quat),
  WC_FIELD(wc_hot, ball_active),
  WC_FIELD(wc_hot, xquat),
  WC_FIELD(wc_hot, npose),
  WC_FIELD(wc_hot, pose_parent),
  WC_FIELD(wc_hot, pose_parts),
  WC_FIELD(wc_hot, pose_desired),
  WC_FIELD(wc_hot, pose_out),
  WC_FIELD(wc_hot, axis_world),
  WC_FIELD(wc_hot, feedforward),
  WC_FIELD(wc_hot, grip_force),
  WC_FIELD(wc_hot, wrench),
  WC_FIELD(wc_hot, distribution),
  WC_FIELD(wc_hot, inv_limit),
  WC_FIELD(wc_hot, wrench_weights),
  WC_FIELD(wc_hot, regularisation),
  WC_FIELD(wc_hot, effort_weight),
  WC_FIELD(wc_hot, nrows),
  WC_FIELD(wc_hot, row_effector),
  WC_FIELD(wc_hot, row_dir),
  WC_FIELD(wc_hot, row_bound),
  WC_FIELD(wc_hot, caps),
  WC_FIELD(wc_hot, point_force),
  WC_FIELD(wc_hot, sweeps),
  WC_FIELD(wc_hot, touch_bounded),
  WC_FIELD(wc_hot, touch_fraction),
  WC_FIELD(wc_hot, actuator_velocity),
  WC_FIELD(wc_hot, bias_velocity),
  WC_FIELD(wc_hot, limit),
  WC_FIELD(wc_hot, touch_scale),
  WC_FIELD(wc_hot, site_xpos),
  WC_FIELD(wc_hot, touch_effector),
  WC_FIELD(wc_hot, effector_site),
  WC_FIELD(wc_hot, effector_root),
  WC_FIELD(wc_hot, effector_body),
  WC_FIELD(wc_hot, touch_kp),
  WC_FIELD(wc_hot, touch_kd),
  WC_FIELD(wc_hot, y_min),
  WC_FIELD(wc_hot, y_max),
  WC_FIELD(wc_hot, z_min),
  WC_FIELD(wc_hot, z_max),
  WC_FIELD(wc_hot, target_given),
  WC_FIELD(wc_hot, target_point),
  WC_FIELD(wc_hot, target_normal),
  WC_FIELD(wc_hot, approach_m),
  WC_FIELD(wc_hot, standoff_m),
  WC_FIELD(wc_hot, damping_max),
  WC_FIELD(wc_hot, nv),
  WC_FIELD(wc_hot, qvel),
  WC_FIELD(wc_hot, velocity_map),
  WC_STRUCT(wc_effort),
  WC_FIELD(wc_effort, nu),
  WC_FIELD(wc_effort, force),
  WC_FIELD(wc_effort, velocity),
  WC_FIELD(wc_effort, inv_limit),
  WC_FIELD(wc_effort, dt),
  WC_FIELD(wc_effort, rms_sum),
  WC_FIELD(wc_effort, work),
  WC_FIELD(wc_effort, ticks),
  WC_STRUCT(wc_ramp),
  WC_FIELD(wc_ramp, nhinge),
  WC_FIELD(wc_ramp, nball),
  WC_FIELD(wc_ramp, hinges),
  WC_FIELD(wc_ramp, start),
  WC_FIELD(wc_ramp, span),
  WC_FIELD(wc_ramp, balls),
  WC_FIELD(wc_ramp, qa),
  WC_FIELD(wc_ramp, qb),
  WC_FIELD(wc_ramp, th),
  WC_FIELD(wc_ramp, sin_th),
  WC_FIELD(wc_ramp, angle),
  WC_FIELD(wc_ramp, quat),
  WC_FIELD(wc_ramp, t0),
  WC_FIELD(wc_ramp, length),
  WC_FIELD(wc_ramp, profile),
  WC_STRUCT(wc_grip_meter),
  WC_FIELD(wc_grip_meter, neff),
  WC_FIELD(wc_grip_meter, window),
  WC_FIELD(wc_grip_meter, eq_effector),
  WC_FIELD(wc_grip_meter, ring),
  WC_FIELD(wc_grip_meter, sum),
  WC_FIELD(wc_grip_meter, peak),
  WC_FIELD(wc_grip_meter, peak_average),
  WC_FIELD(wc_grip_meter, slot),
  WC_FIELD(wc_grip_meter, ticks),
  WC_STRUCT(wc_control),
  WC_FIELD(wc_control, model),
  WC_FIELD(wc_control, data),
  WC_FIELD(wc_control, subtree_vel),
  WC_FIELD(wc_control, hot),
  WC_FIELD(wc_control, ramp),
  WC_FIELD(wc_control, nrelease),
  WC_FIELD(wc_control, release_effector),
  WC_FIELD(wc_control, release_t0),
  WC_FIELD(wc_control, release_t1),
  WC_FIELD(wc_control, release_f0),
  WC_FIELD(wc_control, release_cap),
  WC_FIELD(wc_control, nclose),
  WC_FIELD(wc_control, close_site),
  WC_FIELD(wc_control, close_from),
  WC_FIELD(wc_control, close_to),
  WC_FIELD(wc_control, close_t0),
  WC_FIELD(wc_control, close_t1),
  WC_STRUCT(wc_metrics),
  WC_FIELD(wc_metrics, nu),
  WC_FIELD(wc_metrics, com),
  WC_FIELD(wc_metrics, actuator_force),
  WC_FIELD(wc_metrics, peak_torque),
  WC_FIELD(wc_metrics, fall_drop_m),
  WC_FIELD(wc_metrics, com_z),
  WC_FIELD(wc_metrics, max_com_z),
  WC_FIELD(wc_metrics, fell),
  WC_FIELD(wc_metrics, fall_time_s),
  WC_FIELD(wc_metrics, saturation),
  WC_FIELD(wc_metrics, saturated_samples),
  WC_FIELD(wc_metrics, samples),
  WC_FIELD(wc_metrics, wall_geom),
  WC_FIELD(wc_metrics, torso_body),
  WC_FIELD(wc_metrics, max_wall_penetration_m),
  WC_FIELD(wc_metrics, max_torso_yaw_deg),
  WC_FIELD(wc_metrics, max_torso_roll_deg),
  WC_STRUCT(wc_grip_limits),
  WC_FIELD(wc_grip_limits, model),
  WC_FIELD(wc_grip_limits, contact_force),
  WC_FIELD(wc_grip_limits, neff),
  WC_FIELD(wc_grip_limits, eq_effector),
  WC_FIELD(wc_grip_limits, eq_point),
  WC_FIELD(wc_grip_limits, effector_geom),
  WC_FIELD(wc_grip_limits, wall_geom),
  WC_FIELD(wc_grip_limits, holding),
  WC_FIELD(wc_grip_limits, is_hand),
  WC_FIELD(wc_grip_limits, judged),
  WC_FIELD(wc_grip_limits, pull_n),
  WC_FIELD(wc_grip_limits, friction),
  WC_FIELD(wc_grip_limits, normal),
  WC_FIELD(wc_grip_limits, up),
  WC_FIELD(wc_grip_limits, tolerance_n),
  WC_FIELD(wc_grip_limits, grip_n),
  WC_FIELD(wc_grip_limits, point_n),
  WC_FIELD(wc_grip_limits, contact_n),
  WC_FIELD(wc_grip_limits, excess),
  WC_FIELD(wc_grip_limits, slip),
  WC_FIELD(wc_grip_limits, over_s),
  WC_FIELD(wc_grip_limits, max_overload_s),
  WC_FIELD(wc_grip_limits, limit_s),
  WC_STRUCT(wc_grip_windows),
  WC_FIELD(wc_grip_windows, neff),
  WC_FIELD(wc_grip_windows, window),
  WC_FIELD(wc_grip_windows, grip_n),
  WC_FIELD(wc_grip_windows, holding),
  WC_FIELD(wc_grip_windows, bound_n),
  WC_FIELD(wc_grip_windows, ring),
  WC_FIELD(wc_grip_windows, ring_bound),
  WC_FIELD(wc_grip_windows, held_ticks),
  WC_FIELD(wc_grip_windows, at),
  WC_FIELD(wc_grip_windows, peak_n),
  WC_FIELD(wc_grip_windows, peak_ratio),
  WC_FIELD(wc_grip_windows, capacity),
  WC_FIELD(wc_grip_windows, nmeans),
  WC_FIELD(wc_grip_windows, means),
  WC_FIELD(wc_grip_windows, mean_effector),
  WC_STRUCT(wc_one_sided),
  WC_FIELD(wc_one_sided, neff),
  WC_FIELD(wc_one_sided, is_foot),
  WC_FIELD(wc_one_sided, normal),
  WC_FIELD(wc_one_sided, up),
  WC_FIELD(wc_one_sided, friction),
  WC_FIELD(wc_one_sided, tolerance_n),
  WC_FIELD(wc_one_sided, npoints),
  WC_FIELD(wc_one_sided, points),
  WC_FIELD(wc_one_sided, weights),
  WC_FIELD(wc_one_sided, point_effector),
  WC_FIELD(wc_one_sided, centroid),
  WC_FIELD(wc_one_sided, inverse),
  WC_FIELD(wc_one_sided, sum_weights),
  WC_FIELD(wc_one_sided, pulled),
  WC_FIELD(wc_one_sided, dropped_ticks),
  WC_FIELD(wc_one_sided, wrench_fresh),
  WC_STRUCT(wc_loop),
  WC_FIELD(wc_loop, model),
  WC_FIELD(wc_loop, data),
  WC_FIELD(wc_loop, step),
  WC_FIELD(wc_loop, control),
  WC_FIELD(wc_loop, grip),
  WC_FIELD(wc_loop, metrics),
  WC_FIELD(wc_loop, effort),
  WC_FIELD(wc_loop, substeps),
  WC_FIELD(wc_loop, steps_left),
  WC_FIELD(wc_loop, ticks),
  WC_FIELD(wc_loop, budget_s),
  WC_FIELD(wc_loop, nwarning),
  WC_FIELD(wc_loop, warning),
  WC_FIELD(wc_loop, every_tick),
  WC_FIELD(wc_loop, wake_s),
  WC_FIELD(wc_loop, nwatch),
  WC_FIELD(wc_loop, watch_metric),
  WC_FIELD(wc_loop, watch_below),
  WC_FIELD(wc_loop, ntouch),
  WC_FIELD(wc_loop, touch_geom),
  WC_FIELD(wc_loop, wall_geom),
  WC_FIELD(wc_loop, limits),
  WC_FIELD(wc_loop, windows),
  WC_FIELD(wc_loop, one_sided),
  WC_FIELD(wc_loop, holding_key),
  WC_FIELD(wc_loop, active_key),
  WC_FIELD(wc_loop, tilted),
  WC_FIELD(wc_loop, tilt_tan),
  WC_FIELD(wc_loop, tilt_offset_m),
  WC_FIELD(wc_loop, ncapture),
  WC_FIELD(wc_loop, capture_effector),
  WC_FIELD(wc_loop, capture_radius),
  WC_FIELD(wc_loop, tick_start_s),
  WC_FIELD(wc_loop, record_every),
  WC_FIELD(wc_loop, return_at_record),
  WC_FIELD(wc_loop, stop_on_fall),
  WC_FIELD(wc_loop, ntimer),
  WC_FIELD(wc_loop, timer_at),
  WC_FIELD(wc_loop, timer_since),
  WC_FIELD(wc_loop, timer_after),
};

/* The MuJoCo version whose headers this file was built with (mjModel / mjData layouts differ between versions). */
int wc_mujoco_version(void) { return mjVERSION_HEADER; }

const wc_field* wc_layout(int* n) {
  *n = (int)(sizeof(WC_LAYOUT) / sizeof(WC_LAYOUT[0]));
  return WC_LAYOUT;
}
