// The C++ reference of bench/bench_planning.py: one rigid-body SE(3) problem solved with
// OMPL + FCL, the way OMPL.app checks states (the state's bounds, then one fcl::collide of the
// robot's BVH against the world's), with the same straight-line motion checks as vizmo's local
// planner (steps of `resolution` of the position extent or of pi in rotation; position by
// lerp, rotation by slerp; checked in order up to the first invalid point).
//
// Usage: rigid_plan PROBLEM.txt PLANNER TIME_LIMIT SEED
//   PLANNER: RRTConnect or PRM (PRM stops at its first solution, as OMPL's PRM does).
// Prints one JSON object: solved, exact, time (seconds in solve()), checks, nodes, edges,
// path_length, and checker_time (seconds inside the state checks).
//
// PROBLEM.txt (whitespace-separated numbers after each keyword):
//   robot V F   then V vertices "x y z" (body frame) and F triangles "i j k"
//   world V F   the same, in the world frame
//   bounds lx ly lz hx hy hz
//   start x y z qw qx qy qz
//   goal x y z qw qx qy qz
//   resolution r
//   extent e     (what a position distance is divided by)

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/util/Time.h>

#include <fcl/fcl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;

using Model = fcl::BVHModel<fcl::OBBRSSd>;

struct Pose
{
    double x, y, z, qw, qx, qy, qz;
};

struct Problem
{
    std::shared_ptr<Model> robot, world;
    double low[3], high[3];
    Pose start, goal;
    double resolution = 0.01, extent = 1.0;
};

static std::shared_ptr<Model> readMesh(std::istream &in)
{
    std::size_t vertices, triangles;
    in >> vertices >> triangles;
    std::vector<fcl::Vector3d> points(vertices);
    for (auto &p : points)
        in >> p[0] >> p[1] >> p[2];
    std::vector<fcl::Triangle> faces(triangles);
    for (auto &f : faces)
    {
        std::size_t a, b, c;
        in >> a >> b >> c;
        f.set(a, b, c);
    }
    auto model = std::make_shared<Model>();
    model->beginModel(faces.size(), points.size());
    model->addSubModel(points, faces);
    model->endModel();
    return model;
}

static Pose readPose(std::istream &in)
{
    Pose p;
    in >> p.x >> p.y >> p.z >> p.qw >> p.qx >> p.qy >> p.qz;
    return p;
}

static Problem readProblem(const char *path)
{
    std::ifstream in(path);
    if (!in)
        throw std::runtime_error(std::string("cannot read ") + path);
    Problem problem;
    std::string key;
    while (in >> key)
    {
        if (key == "robot")
            problem.robot = readMesh(in);
        else if (key == "world")
            problem.world = readMesh(in);
        else if (key == "bounds")
            in >> problem.low[0] >> problem.low[1] >> problem.low[2] >> problem.high[0] >> problem.high[1] >>
                problem.high[2];
        else if (key == "start")
            problem.start = readPose(in);
        else if (key == "goal")
            problem.goal = readPose(in);
        else if (key == "resolution")
            in >> problem.resolution;
        else if (key == "extent")
            in >> problem.extent;
        else
            throw std::runtime_error("unknown key " + key);
    }
    if (!problem.robot || !problem.world)
        throw std::runtime_error("the problem needs a robot and a world");
    return problem;
}

// OMPL.app's check: the state within its bounds, then the robot against the world.
class Checker : public ob::StateValidityChecker
{
public:
    Checker(const ob::SpaceInformationPtr &si, const Problem &problem)
      : ob::StateValidityChecker(si)
      , robot_(problem.robot)
      , world_(problem.world, fcl::Transform3d::Identity())
    {
        world_.computeAABB();
    }

    bool isValid(const ob::State *state) const override
    {
        auto began = std::chrono::steady_clock::now();
        ++checks;
        bool valid = si_->satisfiesBounds(state);
        if (valid)
        {
            const auto *s = state->as<ob::SE3StateSpace::StateType>();
            const auto &r = s->rotation();
            fcl::Transform3d pose = fcl::Transform3d::Identity();
            pose.linear() = fcl::Quaterniond(r.w, r.x, r.y, r.z).toRotationMatrix();
            pose.translation() = fcl::Vector3d(s->getX(), s->getY(), s->getZ());
            robot_.setTransform(pose);
            robot_.computeAABB();
            fcl::CollisionRequestd request;
            fcl::CollisionResultd result;
            valid = fcl::collide(&robot_, &world_, request, result) == 0;
        }
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
        return valid;
    }

    mutable unsigned long checks = 0;
    mutable double seconds = 0.0;

private:
    mutable fcl::CollisionObjectd robot_;
    fcl::CollisionObjectd world_;
};

// vizmo's local planner: the number of steps and the points along a motion.
class Motions : public ob::MotionValidator
{
public:
    Motions(const ob::SpaceInformationPtr &si, double resolution, double extent)
      : ob::MotionValidator(si), resolution_(resolution), extent_(extent), point_(si->allocState())
    {
    }

    ~Motions() override
    {
        si_->freeState(point_);
    }

    bool checkMotion(const ob::State *s1, const ob::State *s2) const override
    {
        std::pair<ob::State *, double> unused(nullptr, 0.0);
        return check(s1, s2, unused);
    }

    bool checkMotion(const ob::State *s1, const ob::State *s2, std::pair<ob::State *, double> &lastValid) const override
    {
        return check(s1, s2, lastValid);
    }

private:
    bool check(const ob::State *s1, const ob::State *s2, std::pair<ob::State *, double> &lastValid) const
    {
        const auto *a = s1->as<ob::SE3StateSpace::StateType>();
        const auto *b = s2->as<ob::SE3StateSpace::StateType>();
        auto *p = point_->as<ob::SE3StateSpace::StateType>();
        const auto &ra = a->rotation(), &rb = b->rotation();
        double dx = b->getX() - a->getX(), dy = b->getY() - a->getY(), dz = b->getZ() - a->getZ();
        double along = std::sqrt(dx * dx + dy * dy + dz * dz) / extent_;
        double dot = ra.w * rb.w + ra.x * rb.x + ra.y * rb.y + ra.z * rb.z;
        double sign = dot < 0 ? -1.0 : 1.0;
        double cosine = std::min(std::abs(dot), 1.0);
        double turn = 2.0 * std::acos(cosine) / M_PI;
        long steps = std::max({1L, (long)std::ceil(along / resolution_ - 1e-9), (long)std::ceil(turn / resolution_ - 1e-9)});
        double omega = std::acos(cosine), sine = std::sin(omega);
        for (long k = 1; k <= steps; ++k)
        {
            double t = (double)k / (double)steps;
            double wa = 1.0 - t, wb = t;
            if (sine >= 1e-9)
            {
                wa = std::sin((1.0 - t) * omega) / sine;
                wb = std::sin(t * omega) / sine;
            }
            wb *= sign;
            double w = wa * ra.w + wb * rb.w, x = wa * ra.x + wb * rb.x;
            double y = wa * ra.y + wb * rb.y, z = wa * ra.z + wb * rb.z;
            double norm = std::sqrt(w * w + x * x + y * y + z * z);
            p->setXYZ(a->getX() + t * dx, a->getY() + t * dy, a->getZ() + t * dz);
            p->rotation().w = w / norm;
            p->rotation().x = x / norm;
            p->rotation().y = y / norm;
            p->rotation().z = z / norm;
            if (!si_->isValid(point_))
            {
                if (lastValid.first != nullptr)
                {
                    lastValid.second = (double)(k - 1) / (double)steps;
                    si_->getStateSpace()->interpolate(s1, s2, lastValid.second, lastValid.first);
                }
                ++invalid_;
                return false;
            }
        }
        ++valid_;
        return true;
    }

    double resolution_, extent_;
    ob::State *point_;
};

static void setPose(ob::ScopedState<ob::SE3StateSpace> &state, const Pose &pose)
{
    state->setXYZ(pose.x, pose.y, pose.z);
    state->rotation().w = pose.qw;
    state->rotation().x = pose.qx;
    state->rotation().y = pose.qy;
    state->rotation().z = pose.qz;
}

int main(int argc, char **argv)
{
    if (argc != 5)
    {
        std::cerr << "usage: rigid_plan PROBLEM PLANNER TIME_LIMIT SEED" << std::endl;
        return 2;
    }
    try
    {
        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        ompl::RNG::setSeed(std::stoul(argv[4]));
        Problem problem = readProblem(argv[1]);
        std::string name = argv[2];
        double limit = std::stod(argv[3]);

        auto space = std::make_shared<ob::SE3StateSpace>();
        ob::RealVectorBounds bounds(3);
        for (int i = 0; i < 3; ++i)
        {
            bounds.setLow(i, problem.low[i]);
            bounds.setHigh(i, problem.high[i]);
        }
        space->setBounds(bounds);
        auto si = std::make_shared<ob::SpaceInformation>(space);
        auto checker = std::make_shared<Checker>(si, problem);
        si->setStateValidityChecker(checker);
        si->setMotionValidator(std::make_shared<Motions>(si, problem.resolution, problem.extent));
        si->setup();
        og::SimpleSetup setup(si);
        ob::PlannerPtr planner;
        if (name == "RRTConnect")
            planner = std::make_shared<og::RRTConnect>(si);
        else if (name == "PRM")
            planner = std::make_shared<og::PRM>(si);
        else
            throw std::runtime_error("unknown planner " + name);
        setup.setPlanner(planner);
        ob::ScopedState<ob::SE3StateSpace> start(space), goal(space);
        setPose(start, problem.start);
        setPose(goal, problem.goal);
        setup.setStartAndGoalStates(start, goal);
        setup.setup();
        checker->checks = 0;
        checker->seconds = 0.0;
        auto began = std::chrono::steady_clock::now();
        ob::PlannerStatus status = setup.solve(ob::timedPlannerTerminationCondition(limit));
        double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
        bool solved = setup.haveSolutionPath();
        bool exact = status == ob::PlannerStatus::EXACT_SOLUTION;
        double length = solved ? setup.getSolutionPath().length() : 0.0;
        ob::PlannerData data(si);
        setup.getPlannerData(data);
        std::printf("{\"solved\": %s, \"exact\": %s, \"time\": %.9g, \"checks\": %lu, \"nodes\": %u, "
                    "\"edges\": %u, \"path_length\": %.9g, \"checker_time\": %.9g}\n",
                    solved ? "true" : "false", exact ? "true" : "false", spent, checker->checks,
                    data.numVertices(), data.numEdges(), length, checker->seconds);
    }
    catch (const std::exception &error)
    {
        std::cerr << "rigid_plan: " << error.what() << std::endl;
        return 1;
    }
    return 0;
}
