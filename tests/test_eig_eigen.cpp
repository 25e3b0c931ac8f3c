// test_eig_eigen.cpp - mdq_eig_sym vs Eigen::SelfAdjointEigenSolver and mdq_svd vs
// Eigen::JacobiSVD on random matrices, n = 1..8. Plain checks, non-zero exit on failure.
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "mdq.h"

namespace {

int g_fail = 0;

void check(bool ok, const char *what, int it, double got, double lim)
{
    if (!ok) {
        ++g_fail;
        if (g_fail < 20) std::printf("FAIL %s (case %d): %.3g > %.3g\n", what, it, got, lim);
    }
}

struct Rng {
    uint64_t s;
    double u()
    {
        s ^= s >> 12; s ^= s << 25; s ^= s >> 27;
        return double((s * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
    }
    double sym() { return 2.0 * u() - 1.0; }
};

using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Smallest gap from eigen/singular value k to its neighbours, relative to scale.
double gap(const Eigen::VectorXd &v, int k)
{
    double g = INFINITY;
    if (k > 0) g = std::fmin(g, std::fabs(v(k) - v(k - 1)));
    if (k + 1 < v.size()) g = std::fmin(g, std::fabs(v(k + 1) - v(k)));
    return g;
}

void test_eig(Rng &r, int cases)
{
    for (int it = 0; it < cases; ++it) {
        const int n = 1 + it % 8;
        const double sc = std::pow(10.0, 3 * r.sym());
        RowMat A(n, n);
        for (int i = 0; i < n; ++i)
            for (int j = i; j < n; ++j) A(i, j) = A(j, i) = sc * r.sym();
        double w[8], V[64];
        mdq_status st = mdq_eig_sym(A.data(), n, w, V);
        check(st == MDQ_OK, "eig status", it, st, 0);
        if (st != MDQ_OK) continue;
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
        const Eigen::VectorXd &ew = es.eigenvalues();   // ascending
        const double nrm = A.norm();
        for (int k = 0; k < n; ++k) {
            const double e = std::fabs(w[k] - ew(k));
            check(e <= 1e-12 * nrm, "eigenvalue", it, e, 1e-12 * nrm);
            if (gap(ew, k) < 1e-6 * nrm) continue;      // eigenvector ill-defined
            double dot = 0;
            for (int i = 0; i < n; ++i) dot += V[i * n + k] * es.eigenvectors()(i, k);
            const double e2 = 1.0 - std::fabs(dot);
            check(e2 <= 1e-9, "eigenvector up to sign", it, e2, 1e-9);
        }
    }
}

void test_svd(Rng &r, int cases)
{
    for (int it = 0; it < cases; ++it) {
        const int n = 1 + it % 8;
        const int m = 1 + int(r.u() * 30);
        const double sc = std::pow(10.0, 3 * r.sym());
        RowMat A(m, n);
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < n; ++j) A(i, j) = sc * r.sym();
        if (it % 4 == 3 && n > 1) A.col(n - 1) = 0.5 * A.col(0) - 2.0 * A.col((n - 1) / 2);  // rank n-1
        double s[8], V[64], work[30 * 8];
        mdq_status st = mdq_svd(A.data(), m, n, s, V, work);
        check(st == MDQ_OK, "svd status", it, st, 0);
        if (st != MDQ_OK) continue;
        Eigen::JacobiSVD<Eigen::MatrixXd> sv(A, Eigen::ComputeFullV);
        const Eigen::VectorXd &es = sv.singularValues();   // descending, min(m, n) of them
        const double nrm = A.norm();
        for (int k = 0; k < n; ++k) {
            const double ek = k < es.size() ? es(k) : 0.0;
            const double e = std::fabs(s[k] - ek);
            check(e <= 1e-12 * nrm, "singular value", it, e, 1e-12 * nrm);
            if (k >= es.size() || ek < 1e-6 * nrm || gap(es, k) < 1e-6 * nrm) continue;
            double dot = 0;
            for (int i = 0; i < n; ++i) dot += V[i * n + k] * sv.matrixV()(i, k);
            const double e2 = 1.0 - std::fabs(dot);
            check(e2 <= 1e-9, "right singular vector up to sign", it, e2, 1e-9);
        }
    }
}

}  // namespace

int main()
{
    Rng r{0x9e3779b97f4a7c15ULL};
    test_eig(r, 400);
    test_svd(r, 400);
    if (g_fail) {
        std::printf("%d check(s) failed\n", g_fail);
        return 1;
    }
    std::printf("test_eig_eigen: 400 eig + 400 svd cases agree with Eigen\n");
    return 0;
}
