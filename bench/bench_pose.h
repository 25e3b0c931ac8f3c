// bench_pose.h - Eigen poses and mdq's dual quaternions for the C++ benches (mdq-bench,
// mdq-fourdof-bench): make(R, t) the pose with rotation R and translation t; to_dq / from_dq
// through mdq_dq_from_qt / mdq_dq_to_rt (dq: mdq.h's storage order).
#ifndef MDQ_BENCH_POSE_H
#define MDQ_BENCH_POSE_H

#include <Eigen/Geometry>

#include "mdq.h"

static inline Eigen::Isometry3d make(const Eigen::Matrix3d &R, const Eigen::Vector3d &t)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = t;
    return T;
}

static inline void to_dq(const Eigen::Isometry3d &T, double dq[8])
{
    Eigen::Quaterniond q(T.linear());
    double qa[4] = {q.w(), q.x(), q.y(), q.z()};
    double t[3] = {T.translation()[0], T.translation()[1], T.translation()[2]};
    mdq_dq_from_qt(qa, t, dq);
}

static inline Eigen::Isometry3d from_dq(const double dq[8])
{
    double R[9], t[3];
    mdq_dq_to_rt(dq, R, t);
    Eigen::Matrix3d M;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) M(r, c) = R[3 * r + c];
    return make(M, Eigen::Vector3d(t[0], t[1], t[2]));
}

#endif
