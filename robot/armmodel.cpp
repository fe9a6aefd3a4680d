#include "robot/armmodel.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace evlm::robot {

namespace {

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
    double x = 0, y = 0, z = 0, w = 1;
    pose.rotation.getQuaternion(x, y, z, w);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
    t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
    return t;
}

} // namespace

ArmModel ArmModel::load(const std::string& path) {
    std::ifstream in(path);
    if (!in) {
        throw std::runtime_error(path + ": cannot open the URDF file; check the path");
    }
    std::ostringstream text;
    text << in.rdbuf();
    return fromXml(text.str(), path);
}

ArmModel ArmModel::fromXml(const std::string& xml, const std::string& source) {
    // urdfdom reports through console_bridge on stderr; our own error says what failed.
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
    const urdf::ModelInterfaceSharedPtr urdfModel = urdf::parseURDF(xml);
    if (!urdfModel) {
        throw std::runtime_error(source + ": not a valid URDF (malformed XML, a missing link, or a "
                                          "revolute joint without <limit>)");
    }
    ArmModel model;
    model.name = urdfModel->getName();
    urdf::LinkConstSharedPtr link = urdfModel->getRoot();
    Eigen::Isometry3d pendingFixed = Eigen::Isometry3d::Identity();
    std::size_t revolute = 0;
    bool reachedTcp = false;
    while (link && !reachedTcp) {
        if (link->child_joints.size() != 1) {
            throw std::runtime_error(source + ": link \"" + link->name + "\" has " +
                                     std::to_string(link->child_joints.size()) +
                                     " child joints; the arm must be one chain to \"tcp\"");
        }
        const urdf::JointSharedPtr& joint = link->child_joints.front();
        const Eigen::Isometry3d origin = toIsometry(joint->parent_to_joint_origin_transform);
        if (joint->type == urdf::Joint::REVOLUTE) {
            if (revolute == 6) {
                throw std::runtime_error(source + ": more than six revolute joints");
            }
            if (std::abs(joint->axis.z - 1.0) > 1e-9) {
                throw std::runtime_error(source + ": joint \"" + joint->name +
                                         "\" must turn about its z axis (axis 0 0 1)");
            }
            model.jointNames.push_back(joint->name);
            model.jointOrigins[revolute] = pendingFixed * origin;
            model.lower[revolute] = joint->limits->lower;
            model.upper[revolute] = joint->limits->upper;
            model.velocity[revolute] = joint->limits->velocity;
            pendingFixed = Eigen::Isometry3d::Identity();
            ++revolute;
        } else if (joint->type == urdf::Joint::FIXED) {
            pendingFixed = pendingFixed * origin;
            if (joint->child_link_name == "tool0") {
                model.wrist3ToFlange = pendingFixed;
                pendingFixed = Eigen::Isometry3d::Identity();
            }
        } else {
            throw std::runtime_error(source + ": joint \"" + joint->name +
                                     "\" is neither revolute nor fixed");
        }
        reachedTcp = joint->child_link_name == "tcp";
        link = urdfModel->getLink(joint->child_link_name);
    }
    if (!reachedTcp) {
        throw std::runtime_error(source + ": no chain from the root to a link named \"tcp\"");
    }
    if (revolute != 6) {
        throw std::runtime_error(source + ": " + std::to_string(revolute) +
                                 " revolute joints; a UR arm has six");
    }
    model.flangeToTcp = pendingFixed;
    return model;
}

std::array<Eigen::Isometry3d, 8> ArmModel::linkPoses(const JointVector& q) const {
    // t * origin * Rz(q) for each joint, written out: the route checks thousands of poses a
    // primitive, and Eigen's general 4x4 products and angle-axis conversions were most of it.
    std::array<Eigen::Isometry3d, 8> out;
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < 6; ++i) {
        p += r * jointOrigins[i].translation();
        const Eigen::Matrix3d m = r * jointOrigins[i].linear();
        const double c = std::cos(q[i]);
        const double s = std::sin(q[i]);
        r.col(0) = c * m.col(0) + s * m.col(1);
        r.col(1) = c * m.col(1) - s * m.col(0);
        r.col(2) = m.col(2);
        out[i].linear() = r;
        out[i].translation() = p;
        out[i].makeAffine();
    }
    out[6] = out[5] * wrist3ToFlange;
    out[7] = out[6] * flangeToTcp;
    return out;
}

} // namespace evlm::robot
