/*
 * Global conditioning index of the Agile Eye (3-RRR spherical parallel manipulator):
 * an independent, hand-written C99 peer of the toolkit's compiled CasADi value
 * GlobalIndex(model, grid, ["inv_kappa"]) on the closed-form path. It shares no code
 * with pardesign; agile_eye.py compiles and loads it, agile_eye_numpy.py is the same
 * computation in numpy (see its docstring for the derivation).
 *
 * Geometry, world frame, unit vectors through the centre O: proximal (actuated) axes
 * u_i along x, z, y; distal axes at the home orientation R = I v0_i along y, x, z
 * (u_i . v0_i = 0); home intermediate axes
 * w0_i = cos(a1) u_i + cos(a2) v0_i + sqrt(1 - cos^2 a1 - cos^2 a2) u_i x v0_i.
 *
 * Per pose x = (roll, pitch, yaw) [rad]: R = Rz(yaw) Ry(pitch) Rx(roll), v_i = R v0_i;
 * theta_i [rad] turns w0_i about u_i until w_i . v_i = cos(a2) (the root continuous with
 * theta = 0 at home); G (rows (w_i x v_i)^T / ((u_i x w_i) . v_i)) maps the platform's
 * angular velocity [rad/s] to actuator rates [rad/s]; inv_kappa = sigma_min(G) /
 * sigma_max(G), the inverse 2-norm condition number of the toolkit's E J = G^-1 (no
 * characteristic length: the actuators are revolute). Weight 0 for: unreachable (an
 * inverse-kinematics discriminant <= 0), singular (inv_kappa < SINGULAR_TOLERANCE), and
 * the other assembly mode (det(G) cos(pitch) = det(dtheta/dx) of the sign opposite to
 * its sign at x = 0; zero or NaN kept).
 *
 * C interface (C linkage, no global state, thread-safe):
 *   double agile_eye_gci(const double design[2], int n_poses, const double *points,
 *                        const double *weights, double *feasible_share);
 * design = {alpha1, alpha2} [rad]; points: the 3 x n_poses array in row-major (C) order,
 * roll of pose k at points[k], pitch at points[n_poses + k], yaw at points[2 n_poses + k]
 * [rad] (a C-contiguous numpy array of shape (3, n)); weights: n_poses quadrature weights.
 * Returns sum w m inv_kappa / sum w m (NaN if no pose is feasible) and, if feasible_share
 * is not NULL, stores sum w m / sum w there. Value only, no gradient.
 */

#include <math.h>
#include <stddef.h>

#define SINGULAR_TOLERANCE 1e-3 /* inv_kappa below this is singular (toolkit's IndexSettings default) [-] */
#define ROOT_FLOOR 1e-12        /* floor of the discriminant inside the root (IndexSettings.root_floor) [-] */
#define JACOBI_MAX_SWEEPS 50    /* cyclic Jacobi on a 3x3 converges in a handful of sweeps */

typedef struct {
    double u[3], w0[3], v0[3]; /* axes at home [unit vectors] */
    double uxw0[3];            /* u x w0: where w moves as theta grows, at theta = 0 */
    double s_home;             /* sign of B at home: selects the home root */
} Leg;

static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static double sign(double v) { return (v > 0) - (v < 0); }

/* Home axes of the three legs for link angles a1, a2 [rad]; 0 if no leg can be built. */
static int make_legs(double a1, double a2, Leg legs[3])
{
    static const double U[3][3] = {{1, 0, 0}, {0, 0, 1}, {0, 1, 0}};
    static const double V0[3][3] = {{0, 1, 0}, {1, 0, 0}, {0, 0, 1}};
    double c1 = cos(a1), c2 = cos(a2), side = 1.0 - c1 * c1 - c2 * c2;
    if (!(side > 0)) return 0;
    for (int i = 0; i < 3; ++i) {
        Leg *L = &legs[i];
        double n[3];
        cross(U[i], V0[i], n); /* unit: u_i is orthogonal to v0_i */
        for (int k = 0; k < 3; ++k) {
            L->u[k] = U[i][k];
            L->v0[k] = V0[i][k];
            L->w0[k] = c1 * U[i][k] + c2 * V0[i][k] + sqrt(side) * n[k];
        }
        cross(L->u, L->w0, L->uxw0);
        L->s_home = sign(dot(L->uxw0, L->v0));
    }
    return 1;
}

/* Ascending eigenvalues of a symmetric 3x3 (overwritten) by cyclic Jacobi rotations
 * (Golub and Van Loan, sec. 8.5): accurate to rounding, repeated eigenvalues included. */
static void symmetric_eigenvalues(double a[3][3], double mu[3])
{
    for (int sweep = 0; sweep < JACOBI_MAX_SWEEPS; ++sweep) {
        if (a[0][1] == 0 && a[0][2] == 0 && a[1][2] == 0) break;
        for (int p = 0; p < 2; ++p) {
            for (int q = p + 1; q < 3; ++q) {
                double apq = a[p][q], app = a[p][p], aqq = a[q][q];
                if (apq == 0) continue;
                /* an entry below the rounding of both diagonal entries: drop it */
                if (fabs(app) + 100 * fabs(apq) == fabs(app) && fabs(aqq) + 100 * fabs(apq) == fabs(aqq)) {
                    a[p][q] = a[q][p] = 0;
                    continue;
                }
                double theta = (aqq - app) / (2 * apq);
                double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1)); /* smaller root */
                double c = 1 / sqrt(t * t + 1), s = t * c;
                int r = 3 - p - q; /* the third index */
                double arp = a[r][p], arq = a[r][q];
                a[r][p] = a[p][r] = c * arp - s * arq;
                a[r][q] = a[q][r] = s * arp + c * arq;
                a[p][p] = app - t * apq;
                a[q][q] = aqq + t * apq;
                a[p][q] = a[q][p] = 0;
            }
        }
    }
    double x = a[0][0], y = a[1][1], z = a[2][2], tmp;
    if (x > y) { tmp = x; x = y; y = tmp; }
    if (y > z) { tmp = y; y = z; z = tmp; }
    if (x > y) { tmp = x; x = y; y = tmp; }
    mu[0] = x; mu[1] = y; mu[2] = z;
}

/* Smallest and largest eigenvalues of a symmetric 3x3 by the trigonometric solution of
 * its characteristic cubic (O. K. Smith, Comm. ACM 4(4), 1961): no iteration, what a
 * fast hand-written loop uses; its smallest eigenvalue carries an absolute error of
 * about eps times the largest (the toolkit's formula has the same). */
static void symmetric_extreme_eigenvalues(const double a[3][3], double *lowest, double *highest)
{
    double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    double q = (a[0][0] + a[1][1] + a[2][2]) / 3;
    double d0 = a[0][0] - q, d1 = a[1][1] - q, d2 = a[2][2] - q;
    double p = sqrt((d0 * d0 + d1 * d1 + d2 * d2 + 2 * off) / 6);
    if (p == 0) { /* a multiple of the identity */
        *lowest = *highest = q;
        return;
    }
    /* det((A - q I) / p) / 2 in [-1, 1] up to rounding */
    double r = (d0 * (d1 * d2 - a[1][2] * a[1][2]) - a[0][1] * (a[0][1] * d2 - a[1][2] * a[0][2]) +
                a[0][2] * (a[0][1] * a[1][2] - d1 * a[0][2])) / (2 * p * p * p);
    double phi = acos(fmin(1.0, fmax(-1.0, r))) / 3;
    *highest = q + 2 * p * cos(phi);
    *lowest = q + 2 * p * cos(phi + 2.0943951023931954923); /* + 2 pi / 3 */
}

/* One pose (roll, pitch, yaw) [rad]: returns 1 if reachable; inv_kappa [-] and
 * det(dtheta/dx) = det(G) cos(pitch) through the pointers. ``closed``: the eigenvalues
 * from the cubic's closed form and theta's cosine and sine from t = tan(theta/2)
 * rationally (the fast variant), else by Jacobi and atan/cos/sin (the careful one). */
static inline int pose(const Leg legs[3], double cos_a2, double roll, double pitch, double yaw, double *inv_kappa, double *det,
                       int closed)
{
    double cr = cos(roll), sr = sin(roll), cp = cos(pitch), sp = sin(pitch), cy = cos(yaw), sy = sin(yaw);
    double R[3][3] = {{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
                      {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
                      {-sp, cp * sr, cp * cr}};
    double G[3][3];
    int reachable = 1;
    for (int i = 0; i < 3; ++i) {
        const Leg *L = &legs[i];
        double v[3], w[3], uxw[3], wxv[3];
        for (int k = 0; k < 3; ++k) v[k] = R[k][0] * L->v0[0] + R[k][1] * L->v0[1] + R[k][2] * L->v0[2];
        /* w(theta) . v = A cos(theta) + B sin(theta) + uw uv, with w(theta) = Rodrigues(u, theta) w0 */
        double uw = dot(L->u, L->w0), uv = dot(L->u, v);
        double A = dot(L->w0, v) - uw * uv, B = dot(L->uxw0, v), C = uw * uv - cos_a2;
        /* t = tan(theta/2): (C - A) t^2 + 2 B t + (A + C) = 0, root in the form finite at home */
        double disc = B * B - (C - A) * (A + C);
        if (!(disc > 0)) reachable = 0;
        double t = (A + C) / (-B - L->s_home * sqrt(fmax(disc, ROOT_FLOOR)));
        double ct, st;
        if (closed) { /* cos and sin of 2 atan(t) */
            double tt = t * t;
            ct = (1 - tt) / (1 + tt);
            st = 2 * t / (1 + tt);
        } else {
            double theta = 2 * atan(t);
            ct = cos(theta);
            st = sin(theta);
        }
        for (int k = 0; k < 3; ++k) w[k] = ct * L->w0[k] + st * L->uxw0[k] + (1 - ct) * uw * L->u[k];
        /* d/dt (w . v) = 0: theta_dot (u x w) . v + omega . (v x w) = 0 */
        cross(L->u, w, uxw);
        cross(w, v, wxv);
        double scale = 1 / dot(uxw, v);
        for (int k = 0; k < 3; ++k) G[i][k] = wxv[k] * scale;
    }
    double S[3][3], mu[3];
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) S[a][b] = G[0][a] * G[0][b] + G[1][a] * G[1][b] + G[2][a] * G[2][b]; /* G^T G */
    if (closed) {
        symmetric_extreme_eigenvalues(S, &mu[0], &mu[2]);
    } else {
        symmetric_eigenvalues(S, mu);
    }
    *inv_kappa = sqrt(fmax(mu[0], 0) / mu[2]);
    *det = (G[0][0] * (G[1][1] * G[2][2] - G[1][2] * G[2][1]) - G[0][1] * (G[1][0] * G[2][2] - G[1][2] * G[2][0]) +
            G[0][2] * (G[1][0] * G[2][1] - G[1][1] * G[2][0])) * cp; /* det E = cos(pitch) */
    return reachable;
}

#ifdef __cplusplus
extern "C" {
#endif

static inline double gci(const double design[2], int n_poses, const double *points, const double *weights, double *feasible_share,
                         int closed)
{
    Leg legs[3];
    double num = 0, den = 0, total = 0, ik, det;
    if (!make_legs(design[0], design[1], legs)) {
        if (feasible_share) *feasible_share = 0;
        return NAN;
    }
    double cos_a2 = cos(design[1]);
    pose(legs, cos_a2, 0, 0, 0, &ik, &det, closed); /* the home pose x = 0 */
    double home_sign = isfinite(det) ? sign(det) : 0; /* 0: every pose kept */
    for (int k = 0; k < n_poses; ++k) {
        int reachable = pose(legs, cos_a2, points[k], points[n_poses + k], points[2 * (size_t)n_poses + k], &ik, &det,
                             closed);
        total += weights[k];
        if (reachable && ik >= SINGULAR_TOLERANCE && !(det * home_sign < 0)) {
            num += weights[k] * ik;
            den += weights[k];
        }
    }
    if (feasible_share) *feasible_share = den / total;
    return den > 0 ? num / den : NAN;
}

double agile_eye_gci(const double design[2], int n_poses, const double *points, const double *weights, double *feasible_share)
{
    return gci(design, n_poses, points, weights, feasible_share, 0);
}

double agile_eye_gci_fast(const double design[2], int n_poses, const double *points, const double *weights,
                          double *feasible_share)
{
    return gci(design, n_poses, points, weights, feasible_share, 1);
}

#ifdef __cplusplus
}
#endif
