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
/// mesh. Throws lct::InputError when there is not one mesh per link.
std::vector<LinkModel> link_models(const Mechanism& mechanism, const std::vector<TriMesh>& link_meshes);

}  // namespace lct::render
