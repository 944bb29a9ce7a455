#pragma once
/// The input limits, in one place: every reader of scenarios/ and every flag
/// of the command line that sets the same quantity check these numbers, so a
/// scenario file and `synth --size/--frames/...` accept the same values. A
/// value beyond a limit is bad input (InputError, exit 2) whose message names
/// the file (or the flag), the JSON path and the limit. scenarios/README.md
/// lists them.
namespace lct::limits {

/// Deepest nesting of JSON arrays and objects in any file read (and in a
/// `track --set` value): the scenario reader's copies and merge patches
/// recurse over the document.
inline constexpr int kMaxJsonDepth = 64;

/// Pixels per image side (cameras[*].image_size, `synth --size`, calib.yaml,
/// a recording's frames; kMaxImageSide also a glTF's texture image): at most the renderer's largest framebuffer
/// (render/osmesa_context.hpp), at least what a silhouette can be
/// segmented in (a 10x10 camera is a typo, not a camera).
inline constexpr int kMaxImageSide = 4096;
inline constexpr int kMinImageSide = 16;

/// Frames of a sequence (motion.frames, `synth --frames`); numbered frame
/// files (NNNNNN.png) are numbered below it.
inline constexpr int kMaxFrames = 100000;

/// Moving distractors of a scene (scene.distractors, `synth --distractors`).
inline constexpr int kMaxDistractors = 64;

/// Gaussian image noise, grey levels (scene.noise_sigma_8bit, `synth --noise`).
inline constexpr double kMaxNoiseSigma8bit = 128.0;

/// Gaussian blur of the colour images, pixels (scene.blur_sigma_px, `synth --blur`).
inline constexpr double kMaxBlurSigmaPx = 20.0;

/// Millimetres per unit of a uint16 depth image (cameras[*].depth.scale_mm,
/// calib.yaml depth_scale_mm_i), in (0, kMaxDepthScaleMm]: at 100 mm per
/// unit the 16 bits already span 6.5 km, so a larger scale is a unit
/// mistake (metres written as millimetres).
inline constexpr double kMaxDepthScaleMm = 100.0;

/// Bytes of one frame file (colour or depth PNG): a kMaxImageSide² image of
/// 16-bit RGBA stored without compression is 128 MiB, so any frame the
/// sides allow fits; a bigger file is no frame, and is not read into memory.
inline constexpr long long kMaxImageFileBytes = 256LL << 20;

/// Worker threads a flag may ask for (`synth --threads`, `track
/// --decode-threads`): more is a typo, and the OS would refuse them anyway.
inline constexpr int kMaxThreads = 256;

/// Jobs of one dataset plan (scenarios x variations x seeds x shards of a
/// dataset spec, `lctrack dataset plan`): a plan is a file of one line per
/// job and a Slurm array; a bigger dataset is split into several specs.
inline constexpr long long kMaxDatasetJobs = 100000;

/// Vertices and triangles of one mesh file (after triangulation), and the
/// bytes of each file a mesh is read from (the mesh itself, a glTF's
/// external buffers and images): a scan with more is decimated first; the
/// renderer draws every triangle of every link per camera and per hypothesis.
inline constexpr long long kMaxMeshVertices = 10000000;
inline constexpr long long kMaxMeshTriangles = 20000000;
inline constexpr long long kMaxMeshFileBytes = 1LL << 30;
/// A URDF file and its extras file (robot descriptions with many links are a few MB), its
/// <link> elements (a humanoid has ~100; urdfdom and the importer walk the
/// tree recursively) and its XML nesting (a URDF nests ~5 deep; TinyXML
/// parses recursively, so a deeper file is refused before it sees it).
inline constexpr long long kMaxUrdfFileBytes = 64LL << 20;
inline constexpr int kMaxUrdfLinks = 4096;
inline constexpr int kMaxXmlDepth = 64;

/// Holes per tracked mesh of `mesh-defects --holes` (each hole is tested
/// against every triangle of the subdivided mesh).
inline constexpr int kMaxMeshHoles = 1000;

/// Iterations and rounds of the tracker's options (segmentation.iterations,
/// near_iterations, refine_iterations, outer_iterations,
/// first_frame_extra_iterations, pyramid_rounds, coarse_rounds): each runs per frame, so a typo such as 2000000000 would
/// hang the run instead of failing.
inline constexpr int kMaxTrackerIterations = 1000;

/// Hypotheses and candidates of the tracker's searches (recovery_hypotheses,
/// recovery_candidates): each hypothesis is a render per camera.
inline constexpr int kMaxSearchHypotheses = 10000;

}  // namespace lct::limits
