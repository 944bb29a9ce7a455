#pragma once
/// The render models of a mechanism's links (Renderer::set_links) from its
/// link meshes, with one rule for every caller (synth, tracker, tests).
#include <vector>

#include "core/mechanism.hpp"
#include "core/mesh.hpp"
#include "render/renderer.hpp"

namespace lct::render {

/// One LinkModel per link of `mechanism`, in link order: the link's role, and
/// its mesh from `link_meshes` (one per link, link frame, metres), except that
/// a hidden link (LinkRole::kHidden, never drawn) and an empty mesh give no
/// mesh. `link_textures` (MechanismModel::link_textures: one per link, may
/// be shorter; an empty Mat or a missing entry is an untextured link) gives
/// each drawn mesh its texture. Throws std::logic_error when there is not
/// one mesh per link.
std::vector<LinkModel> link_models(const Mechanism& mechanism, const std::vector<TriMesh>& link_meshes,
                                   const std::vector<cv::Mat>& link_textures = {});

}  // namespace lct::render
