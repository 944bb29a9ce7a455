#pragma once
/// The GL core-profile entry points render/ uses, loaded through
/// GlContext::get_proc_address (no GLEW/GLAD). Internal to render/.
#include <GL/glcorearb.h>

#include "render/gl_context.hpp"

namespace lct::render {

// X-macro: (name, PFN type). One line per function the renderer calls.
#define LCT_GL_FUNCTIONS(X)                                           \
  X(glGetString, PFNGLGETSTRINGPROC)                                  \
  X(glGetIntegerv, PFNGLGETINTEGERVPROC)                              \
  X(glGetError, PFNGLGETERRORPROC)                                    \
  X(glEnable, PFNGLENABLEPROC)                                        \
  X(glDisable, PFNGLDISABLEPROC)                                      \
  X(glCullFace, PFNGLCULLFACEPROC)                                    \
  X(glFrontFace, PFNGLFRONTFACEPROC)                                  \
  X(glDepthFunc, PFNGLDEPTHFUNCPROC)                                  \
  X(glDepthMask, PFNGLDEPTHMASKPROC)                                  \
  X(glViewport, PFNGLVIEWPORTPROC)                                    \
  X(glScissor, PFNGLSCISSORPROC)                                      \
  X(glClearBufferfv, PFNGLCLEARBUFFERFVPROC)                          \
  X(glClearBufferuiv, PFNGLCLEARBUFFERUIVPROC)                        \
  X(glDrawBuffers, PFNGLDRAWBUFFERSPROC)                              \
  X(glReadBuffer, PFNGLREADBUFFERPROC)                                \
  X(glReadPixels, PFNGLREADPIXELSPROC)                                \
  X(glPixelStorei, PFNGLPIXELSTOREIPROC)                              \
  X(glGenFramebuffers, PFNGLGENFRAMEBUFFERSPROC)                      \
  X(glDeleteFramebuffers, PFNGLDELETEFRAMEBUFFERSPROC)                \
  X(glBindFramebuffer, PFNGLBINDFRAMEBUFFERPROC)                      \
  X(glFramebufferRenderbuffer, PFNGLFRAMEBUFFERRENDERBUFFERPROC)      \
  X(glCheckFramebufferStatus, PFNGLCHECKFRAMEBUFFERSTATUSPROC)        \
  X(glGenRenderbuffers, PFNGLGENRENDERBUFFERSPROC)                    \
  X(glDeleteRenderbuffers, PFNGLDELETERENDERBUFFERSPROC)              \
  X(glBindRenderbuffer, PFNGLBINDRENDERBUFFERPROC)                    \
  X(glRenderbufferStorage, PFNGLRENDERBUFFERSTORAGEPROC)              \
  X(glGenBuffers, PFNGLGENBUFFERSPROC)                                \
  X(glDeleteBuffers, PFNGLDELETEBUFFERSPROC)                          \
  X(glBindBuffer, PFNGLBINDBUFFERPROC)                                \
  X(glBufferData, PFNGLBUFFERDATAPROC)                                \
  X(glGenVertexArrays, PFNGLGENVERTEXARRAYSPROC)                      \
  X(glDeleteVertexArrays, PFNGLDELETEVERTEXARRAYSPROC)                \
  X(glBindVertexArray, PFNGLBINDVERTEXARRAYPROC)                      \
  X(glEnableVertexAttribArray, PFNGLENABLEVERTEXATTRIBARRAYPROC)      \
  X(glVertexAttribPointer, PFNGLVERTEXATTRIBPOINTERPROC)              \
  X(glCreateShader, PFNGLCREATESHADERPROC)                            \
  X(glShaderSource, PFNGLSHADERSOURCEPROC)                            \
  X(glCompileShader, PFNGLCOMPILESHADERPROC)                          \
  X(glGetShaderiv, PFNGLGETSHADERIVPROC)                              \
  X(glGetShaderInfoLog, PFNGLGETSHADERINFOLOGPROC)                    \
  X(glDeleteShader, PFNGLDELETESHADERPROC)                            \
  X(glCreateProgram, PFNGLCREATEPROGRAMPROC)                          \
  X(glAttachShader, PFNGLATTACHSHADERPROC)                            \
  X(glLinkProgram, PFNGLLINKPROGRAMPROC)                              \
  X(glGetProgramiv, PFNGLGETPROGRAMIVPROC)                            \
  X(glGetProgramInfoLog, PFNGLGETPROGRAMINFOLOGPROC)                  \
  X(glDeleteProgram, PFNGLDELETEPROGRAMPROC)                          \
  X(glUseProgram, PFNGLUSEPROGRAMPROC)                                \
  X(glGetUniformLocation, PFNGLGETUNIFORMLOCATIONPROC)                \
  X(glUniformMatrix4fv, PFNGLUNIFORMMATRIX4FVPROC)                    \
  X(glUniformMatrix3fv, PFNGLUNIFORMMATRIX3FVPROC)                    \
  X(glUniform3f, PFNGLUNIFORM3FPROC)                                  \
  X(glUniform1f, PFNGLUNIFORM1FPROC)                                  \
  X(glUniform1i, PFNGLUNIFORM1IPROC)                                  \
  X(glUniform1ui, PFNGLUNIFORM1UIPROC)                                \
  X(glDrawElements, PFNGLDRAWELEMENTSPROC)                            \
  X(glGenTextures, PFNGLGENTEXTURESPROC)                              \
  X(glDeleteTextures, PFNGLDELETETEXTURESPROC)                        \
  X(glBindTexture, PFNGLBINDTEXTUREPROC)                              \
  X(glActiveTexture, PFNGLACTIVETEXTUREPROC)                          \
  X(glTexImage2D, PFNGLTEXIMAGE2DPROC)                                \
  X(glTexParameteri, PFNGLTEXPARAMETERIPROC)                          \
  X(glGenerateMipmap, PFNGLGENERATEMIPMAPPROC)

/// Function table of one context. Every pointer is non-null after load().
struct GlFunctions {
#define LCT_GL_DECLARE(name, type) type name = nullptr;
  LCT_GL_FUNCTIONS(LCT_GL_DECLARE)
#undef LCT_GL_DECLARE

  /// Loads every entry point from the (current) context; throws
  /// std::runtime_error naming the first missing function.
  void load(const GlContext& context);
};

}  // namespace lct::render
