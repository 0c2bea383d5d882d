#pragma once
// The simulated table-top world that the software camera renders: primitives with procedural
// or image textures, lights, and ray casting into it (to aim the simulated laser).
//
// Frames and units: every pose and point is in base_link (REP-103: metres, z up) unless its
// name says otherwise. Colours are linear RGB (R, G, B order) reflectances or radiances where
// 1.0 is the white level of the camera at exposure 1.

#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <vector>

namespace laserbt::drivers::sim {

/// How a material's reflectance varies over its surface. Pattern coordinates are metres on the
/// surface (see Primitive for each shape's (u, v) mapping).
enum class Pattern {
  kPlain,    ///< uniform `color`
  kWood,     ///< growth rings and grain between `color` (early wood) and `color2` (late wood)
  kCloth,    ///< woven threads: warp `color`, weft `color2`
  kTiles,    ///< square tiles of `color` with per-tile variation, grout lines of `color2`
  kChecker,  ///< printed pattern: checker of `color`/`color2` with coloured dots in between
  kImage,    ///< `Scene::images[image]`: stretched over a rectangle; tiled with period
             ///< `pattern_scale` on other shapes
};

/// Surface appearance. Defaults: matte light-grey plastic.
struct Material {
  Pattern pattern = Pattern::kPlain;
  Eigen::Vector3d color{0.8, 0.8, 0.8};   ///< diffuse reflectance, linear RGB 0..1
  Eigen::Vector3d color2{0.4, 0.4, 0.4};  ///< second pattern colour, linear RGB 0..1
  double pattern_scale = 0.02;  ///< pattern period [m] (ring spacing, thread, tile, checker)
  int image = -1;               ///< Pattern::kImage: index into Scene::images
  double specular = 0.0;        ///< Phong specular reflectance 0..1 (glossy surfaces 0.4..1)
  double shininess = 40.0;      ///< Phong exponent (higher: smaller, sharper highlight)
  /// Strength of the light the surface scatters sideways under a laser (the red halo around
  /// the spot): ~1.5 paper, 1 matte plastic, 0.4 black plastic, 0.3 glossy lacquer.
  double scattering = 1.0;
  /// Self-emitted radiance, linear RGB (LEDs, screens). Values above 1 saturate the camera.
  Eigen::Vector3d emission{0.0, 0.0, 0.0};

  static Material plain(const Eigen::Vector3d& color);
  static Material white();                               ///< matte white paper/plastic
  static Material black();                               ///< matte black plastic
  static Material glossy(const Eigen::Vector3d& color);  ///< lacquered, strong highlight
  static Material wood();                                ///< light oak table top
  static Material cloth(const Eigen::Vector3d& warp, const Eigen::Vector3d& weft);
  static Material tiles();                   ///< beige tiles, grey grout
  static Material checker();                 ///< colourful printed pattern
  static Material printed(int image_index);  ///< white paper printed with Scene::images[i]
  static Material led(const Eigen::Vector3d& emission);  ///< self-luminous dot
};

/// Shapes the renderer knows. Each shape has its own frame, placed by Primitive::X_BaseShape.
enum class Shape {
  kRectangle,  ///< flat, in the shape's xy plane, facing +z; dims = (size_x, size_y, -)
  kBox,        ///< centred; dims = full sizes (x, y, z)
  kSphere,     ///< centred; dims = (radius, -, -)
  kCylinder,   ///< centred, axis z, capped; dims = (radius, length, -)
  kCapsule,    ///< centred segment along z of `length`, radius; dims = (radius, length, -)
};

/// One object of the world. Cheap to copy and to move: updating the arm each frame means
/// overwriting X_BaseShape of its primitives (or truncating and re-appending them).
///
/// Texture (u, v) coordinates [m], with u growing to the image's right and v to its top:
/// rectangle: u = x, v = y of the shape frame (an image appears upright seen from +z, image
/// columns along +x, rows along -y); box faces: the two face-plane coordinates; cylinder and
/// capsule: u = arc length around z, v = z; sphere: u = longitude * r, v = latitude * r.
struct Primitive {
  Shape shape = Shape::kBox;
  Eigen::Isometry3d X_BaseShape = Eigen::Isometry3d::Identity();  ///< shape frame in base_link
  Eigen::Vector3d dims{0.1, 0.1, 0.1};  ///< sizes [m], meaning per Shape above
  Material material;

  static Primitive rectangle(const Eigen::Isometry3d& X_BaseShape, double size_x, double size_y,
                             const Material& material);
  static Primitive box(const Eigen::Isometry3d& X_BaseShape, const Eigen::Vector3d& size,
                       const Material& material);
  static Primitive sphere(const Eigen::Vector3d& center, double radius, const Material& material);
  static Primitive cylinder(const Eigen::Isometry3d& X_BaseShape, double radius, double length,
                            const Material& material);
  static Primitive capsule(const Eigen::Isometry3d& X_BaseShape, double radius, double length,
                           const Material& material);
};

/// An 8-bit sRGB image used as a texture (row-major, rows top to bottom, RGB interleaved).
struct TextureImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
};

/// Lights of the room. Defaults: an evenly lit office. Dim room: ambient ~0.06, key ~0.2;
/// bright: ambient ~0.5, key ~0.9. Light colour goes in the RGB components.
struct Lighting {
  Eigen::Vector3d ambient{0.3, 0.3, 0.3};        ///< ambient irradiance, linear RGB
  Eigen::Vector3d key{0.7, 0.7, 0.7};            ///< key (point) light irradiance, linear RGB
  Eigen::Vector3d key_position{0.6, -0.3, 1.8};  ///< key light position [m] in base_link
  /// Camera gain applied to all light before tone mapping (auto exposure in a dim room ~2).
  /// The colour noise grows with sqrt(exposure).
  double exposure = 1.0;
  /// Rolling-shutter flicker: row y of the image sees the room's light (ambient, key, the
  /// background) times row_gain[y], as rows exposed at different times under a lamp that
  /// flickers do. Emission (LEDs) and the laser are not scaled. Empty: 1 for every row; else
  /// one entry per image row, each >= 0.
  std::vector<double> row_gain;
};

/// The world: primitives, the images they use, and the lights.
struct Scene {
  std::vector<Primitive> primitives;
  std::vector<TextureImage> images;
  Lighting lighting;

  /// Appends and returns the primitive's index.
  int add(const Primitive& primitive);
  /// Appends and returns the image's index for Material::image().
  int addImage(TextureImage image);
};

/// The first surface a ray meets.
struct RayHit {
  double distance = 0.0;   ///< along the ray [m] (the direction is normalised first)
  Eigen::Vector3d point;   ///< [m] in base_link
  Eigen::Vector3d normal;  ///< unit outward surface normal in base_link
  int primitive = -1;      ///< index into Scene::primitives
};

/// Casts a ray from `origin` [m, base_link] along `direction` (any non-zero length) and
/// returns the nearest hit closer than `max_distance` [m], or nullopt when the ray escapes.
/// Throws std::invalid_argument on a zero direction.
std::optional<RayHit> castRay(const Scene& scene, const Eigen::Vector3d& origin,
                              const Eigen::Vector3d& direction, double max_distance = 100.0);

/// Pose of a camera optical frame (z forward, x right, y down) at `eye` looking at `target`,
/// with image "up" as close to +z of base_link as possible. Both points in base_link [m].
/// Throws std::invalid_argument when eye == target or when looking straight up or down.
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

}  // namespace laserbt::drivers::sim
