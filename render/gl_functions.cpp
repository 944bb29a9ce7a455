#include "render/gl_functions.hpp"

#include <stdexcept>
#include <string>

namespace lct::render {

void GlFunctions::load(const GlContext& context) {
#define LCT_GL_LOAD(name, type)                                                        \
  name = reinterpret_cast<type>(context.get_proc_address(#name));                      \
  if (name == nullptr) {                                                               \
    throw std::runtime_error(std::string("render: GL function ") + #name +             \
                             " is not available in the context (" + context.description() + \
                             ")");                                                     \
  }
  LCT_GL_FUNCTIONS(LCT_GL_LOAD)
#undef LCT_GL_LOAD
}

}  // namespace lct::render
