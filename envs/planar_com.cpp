#include "envs/planar_com.h"

#include <cmath>

#include <fmt/format.h>
#include <torch/torch.h>

#include "cdm/core/error.h"

namespace cdm::envs {

namespace {

bool is_identity_quat(const mjtNum* q) { return q[0] == 1 && q[1] == 0 && q[2] == 0 && q[3] == 0; }

}  // namespace

PlanarCom::PlanarCom(const mjModel* m) {
  auto fail = [](const std::string& why) { throw Error(fmt::format("PlanarCom: the model is not planar: {}", why)); };
  std::vector<int> index(static_cast<size_t>(m->nbody), -1);
  double total = 0;
  for (int b = 1; b < m->nbody; ++b) total += m->body_mass[b];
  if (!(total > 0)) fail("it has no mass");
  for (int b = 1; b < m->nbody; ++b) {
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    const std::string label = name ? name : fmt::format("#{}", b);
    const bool root = m->body_parentid[b] == 0;
    if (root && !bodies_.empty()) fail("the world has more than one child body");
    if (!root && bodies_.empty()) fail("the first body is not a child of the world");
    if (!is_identity_quat(m->body_quat + 4 * b)) fail(fmt::format("body '{}' has a rotated frame", label));
    if (m->body_pos[3 * b + 1] != 0 || m->body_ipos[3 * b + 1] != 0) fail(fmt::format("body '{}' is off the x–z plane", label));
    Body body{};
    body.parent = root ? -1 : index[static_cast<size_t>(m->body_parentid[b])];
    body.hinge = -1;
    int slides = 0;
    for (int j = m->body_jntadr[b]; j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
      const mjtNum* axis = m->jnt_axis + 3 * j;
      if (m->jnt_type[j] == mjJNT_SLIDE && root) {
        ++slides;
        continue;
      }
      if (m->jnt_type[j] != mjJNT_HINGE || axis[0] != 0 || axis[2] != 0 || std::abs(axis[1]) != 1 || body.hinge >= 0) {
        fail(fmt::format("body '{}' needs exactly one hinge about ±y (and the root also slides)", label));
      }
      body.hinge = static_cast<int>(hinge_qpos_.size());
      hinge_qpos_.push_back(m->jnt_qposadr[j]);
      hinge_dof_.push_back(m->jnt_dofadr[j]);
      body.sign = axis[1];
      body.anchor[0] = m->jnt_pos[3 * j];
      body.anchor[1] = m->jnt_pos[3 * j + 2];
    }
    if (body.hinge < 0 || (root && slides != 2)) fail(fmt::format("body '{}' has unexpected joints", label));
    // The root's reference point is its slid origin, so its own offset is zero.
    body.lever[0] = (root ? 0.0 : m->body_pos[3 * b]) + body.anchor[0];
    body.lever[1] = (root ? 0.0 : m->body_pos[3 * b + 2]) + body.anchor[1];
    body.com[0] = m->body_ipos[3 * b];
    body.com[1] = m->body_ipos[3 * b + 2];
    body.mass_share = m->body_mass[b] / total;
    index[static_cast<size_t>(b)] = static_cast<int>(bodies_.size());
    bodies_.push_back(body);
  }
  if (bodies_.empty()) fail("it has no bodies");
}

std::pair<torch::Tensor, torch::Tensor> PlanarCom::offset(const torch::Tensor& angles, const torch::Tensor& rates) const {
  // A frame turned by φ about +y maps (x, z) to (x cos φ + z sin φ, −x sin φ + z cos φ);
  // the x part changes at rate φ̇ times the z part.
  const size_t n = bodies_.size();
  std::vector<torch::Tensor> phi(n), omega(n), cos_phi(n), sin_phi(n), ox(n), vx(n);
  auto sum = torch::zeros({angles.size(0)}, angles.options());
  auto rate = torch::zeros({angles.size(0)}, angles.options());
  for (size_t i = 0; i < n; ++i) {
    const Body& b = bodies_[i];
    const auto q = angles.select(1, b.hinge), qd = rates.select(1, b.hinge);
    torch::Tensor base_x, base_v;
    if (b.parent < 0) {
      phi[i] = b.sign * q;
      omega[i] = b.sign * qd;
      base_x = torch::full_like(q, b.lever[0]);
      base_v = torch::zeros_like(q);
    } else {
      const auto p = static_cast<size_t>(b.parent);
      phi[i] = phi[p] + b.sign * q;
      omega[i] = omega[p] + b.sign * qd;
      base_x = ox[p] + b.lever[0] * cos_phi[p] + b.lever[1] * sin_phi[p];
      base_v = vx[p] + omega[p] * (-b.lever[0] * sin_phi[p] + b.lever[1] * cos_phi[p]);
    }
    cos_phi[i] = phi[i].cos();
    sin_phi[i] = phi[i].sin();
    // Origin = anchor − R(φ)·anchor (body frame), on top of the parent's frame.
    ox[i] = base_x - (b.anchor[0] * cos_phi[i] + b.anchor[1] * sin_phi[i]);
    vx[i] = base_v - omega[i] * (-b.anchor[0] * sin_phi[i] + b.anchor[1] * cos_phi[i]);
    const auto com_x = ox[i] + b.com[0] * cos_phi[i] + b.com[1] * sin_phi[i];
    const auto com_v = vx[i] + omega[i] * (-b.com[0] * sin_phi[i] + b.com[1] * cos_phi[i]);
    sum = sum + b.mass_share * com_x;
    rate = rate + b.mass_share * com_v;
  }
  return {sum, rate};
}

}  // namespace cdm::envs
