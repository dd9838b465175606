#pragma once
// Centre-of-mass kinematics of a planar MuJoCo model, batched on tensors.
//
// The model moves in the x–z plane: its root body (the world's only child) carries
// slides along x and z and one hinge about y, every other body one hinge about ±y,
// and no body frame is rotated. The reference point is the origin the root slides
// move (for HalfCheetah and Walker2d, qpos[0] is its x). From the hinge angles and
// rates alone, PlanarCom gives the x offset of the whole model's centre of mass from
// that point and the offset's rate of change, so that
//   com_x = qpos[0] + offset,   com_ẋ = qvel[0] + offset_rate.
// The batched forward rewards use it to recover rootx progress from observations
// that omit rootx: Δqpos[0] = Δcom_x − Δoffset.

#include <utility>
#include <vector>

#include <mujoco/mujoco.h>
#include <torch/types.h>

namespace cdm::envs {

class PlanarCom {
 public:
  // Reads the body tree from `model`; throws cdm::Error if it is not planar as above.
  explicit PlanarCom(const mjModel* model);

  // Number of hinges (root hinge first, then in qpos order).
  int hinges() const { return static_cast<int>(hinge_qpos_.size()); }
  // qpos and qvel index of each hinge.
  const std::vector<int>& hinge_qpos() const { return hinge_qpos_; }
  const std::vector<int>& hinge_dof() const { return hinge_dof_; }

  // angles, rates: [B, hinges()] (qpos and qvel of the hinges, in hinges() order).
  // Returns {offset [B], offset_rate [B]} in the angles' dtype.
  std::pair<torch::Tensor, torch::Tensor> offset(const torch::Tensor& angles, const torch::Tensor& rates) const;

 private:
  struct Body {
    int parent;         // index into bodies_, −1 for the root
    int hinge;          // column of its hinge in angles/rates
    double sign;        // +1 for a hinge about +y, −1 about −y
    double lever[2];    // (x, z) from the parent's origin to the hinge anchor, in the parent frame
    double anchor[2];   // (x, z) of the hinge anchor in the body frame
    double com[2];      // (x, z) of the body's centre of mass in the body frame
    double mass_share;  // body mass / total mass
  };
  std::vector<Body> bodies_;
  std::vector<int> hinge_qpos_;
  std::vector<int> hinge_dof_;
};

}  // namespace cdm::envs
