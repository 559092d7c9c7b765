#include "waco/render/offscreen.hpp"

#include <GL/osmesa.h>
#include <png.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "waco/common/io.hpp"

namespace waco::render {

struct OffscreenRenderer::Impl {
  const mjModel* model = nullptr;
  int width = 0, height = 0;
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> buffer;   // OSMesa's RGBA color buffer
  mjvScene scene;
  mjrContext con;
  mjvOption opt;
  bool scene_made = false, con_made = false;
  std::vector<Eigen::Vector3d> half_extent;   // per geom, in its frame (lazily)
  // Removes the static world's geoms whose lowest point lies above cut_z_m.
  void CutAbove(double cut_z_m);
};

namespace {
// Half extents of a geom along its own axes: a box's half sizes, a mesh's
// largest vertex coordinates, the bounding sphere of anything else.
Eigen::Vector3d GeomHalfExtent(const mjModel* m, int g) {
  if (m->geom_type[g] == mjGEOM_BOX) return Eigen::Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
  if (m->geom_type[g] == mjGEOM_MESH && m->geom_dataid[g] >= 0) {
    const int mesh = m->geom_dataid[g];
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    for (int v = m->mesh_vertadr[mesh]; v < m->mesh_vertadr[mesh] + m->mesh_vertnum[mesh]; ++v)
      for (int k = 0; k < 3; ++k) e[k] = std::max(e[k], std::abs(static_cast<double>(m->mesh_vert[3 * v + k])));
    return e;
  }
  return Eigen::Vector3d::Constant(m->geom_rbound[g]);
}
}  // namespace

void OffscreenRenderer::Impl::CutAbove(double cut_z_m) {
  if (!std::isfinite(cut_z_m)) return;
  if (half_extent.empty())
    for (int g = 0; g < model->ngeom; ++g) half_extent.push_back(GeomHalfExtent(model, g));
  int kept = 0;
  for (int i = 0; i < scene.ngeom; ++i) {
    const mjvGeom& g = scene.geoms[i];
    bool cut = false;
    if (g.objtype == mjOBJ_GEOM && g.objid >= 0 && g.objid < model->ngeom && model->geom_bodyid[g.objid] == 0) {
      const Eigen::Vector3d& e = half_extent[g.objid];
      const double reach = std::abs(g.mat[6]) * e.x() + std::abs(g.mat[7]) * e.y() + std::abs(g.mat[8]) * e.z();
      cut = g.pos[2] - reach > cut_z_m;
    }
    if (!cut) scene.geoms[kept++] = g;
  }
  scene.ngeom = kept;
}

OffscreenRenderer::OffscreenRenderer(const mjModel* model, int width, int height) : impl_(std::make_unique<Impl>()) {
  if (!model) throw std::invalid_argument("OffscreenRenderer: null model");
  if (width > model->vis.global.offwidth || height > model->vis.global.offheight)
    throw std::invalid_argument("OffscreenRenderer: " + std::to_string(width) + "x" + std::to_string(height) +
                                " exceeds the model's off-screen buffer " + std::to_string(model->vis.global.offwidth) +
                                "x" + std::to_string(model->vis.global.offheight));
  Impl& s = *impl_;
  s.model = model;
  s.width = width;
  s.height = height;
  s.ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!s.ctx) throw std::runtime_error("OSMesa: cannot create a context (is libosmesa6 installed?)");
  // MuJoCo renders into its own off-screen framebuffer; the window buffer only
  // needs to exist, so it can stay small.
  s.buffer.assign(static_cast<std::size_t>(width) * height * 4, 0);
  if (!OSMesaMakeCurrent(s.ctx, s.buffer.data(), GL_UNSIGNED_BYTE, width, height))
    throw std::runtime_error("OSMesa: OSMesaMakeCurrent failed");
  mjv_defaultScene(&s.scene);
  mjr_defaultContext(&s.con);
  mjv_defaultOption(&s.opt);
  mjv_makeScene(model, &s.scene, 5000);
  s.scene_made = true;
  mjr_makeContext(model, &s.con, mjFONTSCALE_150);
  s.con_made = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &s.con);
  if (s.con.currentBuffer != mjFB_OFFSCREEN)
    throw std::runtime_error("MuJoCo: the off-screen framebuffer is not available in this GL context");
}

OffscreenRenderer::~OffscreenRenderer() {
  Impl& s = *impl_;
  if (s.con_made) mjr_freeContext(&s.con);
  if (s.scene_made) mjv_freeScene(&s.scene);
  if (s.ctx) OSMesaDestroyContext(s.ctx);
}

Image OffscreenRenderer::Render(mjData* data, const CameraView& view, const std::vector<Decoration>& extra) {
  Impl& s = *impl_;
  if (!OSMesaMakeCurrent(s.ctx, s.buffer.data(), GL_UNSIGNED_BYTE, s.width, s.height))
    throw std::runtime_error("OSMesa: OSMesaMakeCurrent failed");
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FREE;
  for (int k = 0; k < 3; ++k) cam.lookat[k] = view.lookat[k];
  cam.distance = view.distance_m;
  cam.azimuth = view.azimuth_rad * 180.0 / M_PI;
  cam.elevation = view.elevation_rad * 180.0 / M_PI;
  mjv_updateScene(s.model, data, &s.opt, nullptr, &cam, mjCAT_ALL, &s.scene);
  s.CutAbove(view.cut_above_z_m);
  for (const Decoration& d : extra) {
    if (s.scene.ngeom >= s.scene.maxgeom) break;
    mjvGeom* g = s.scene.geoms + s.scene.ngeom++;
    mjtNum size[3] = {d.size_m.x(), d.size_m.y(), d.size_m.z()};
    mjtNum pos[3] = {d.position_m.x(), d.position_m.y(), d.position_m.z()};
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    int type = mjGEOM_SPHERE;
    if (d.shape == Decoration::Shape::kDisc) {
      type = mjGEOM_CYLINDER;
      const Eigen::Vector3d z = d.normal.normalized();
      const Eigen::Vector3d a = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
      R.col(0) = a.cross(z).normalized();
      R.col(1) = z.cross(R.col(0));
      R.col(2) = z;
      size[1] = size[0];
    } else if (d.shape == Decoration::Shape::kBox) {
      type = mjGEOM_BOX;
    }
    mjtNum mat[9];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) mat[3 * r + c] = R(r, c);
    const float rgba[4] = {d.rgba[0], d.rgba[1], d.rgba[2], d.rgba[3]};
    mjv_initGeom(g, type, size, pos, mat, rgba);
    g->category = mjCAT_DECOR;
  }
  mjrRect viewport = {0, 0, s.width, s.height};
  mjr_render(viewport, &s.scene, &s.con);
  Image img;
  img.width = s.width;
  img.height = s.height;
  std::vector<unsigned char> raw(static_cast<std::size_t>(s.width) * s.height * 3);
  mjr_readPixels(raw.data(), nullptr, viewport, &s.con);
  // GL rows are bottom-up.
  img.rgb.resize(raw.size());
  const std::size_t row = static_cast<std::size_t>(s.width) * 3;
  for (int y = 0; y < s.height; ++y)
    std::copy(raw.begin() + static_cast<std::ptrdiff_t>((s.height - 1 - y) * row),
              raw.begin() + static_cast<std::ptrdiff_t>((s.height - y) * row),
              img.rgb.begin() + static_cast<std::ptrdiff_t>(y * row));
  if (LuminanceStdDev(img) < 2.0)
    throw std::runtime_error("render produced a blank frame (luminance std dev < 2): the GL context drew nothing");
  return img;
}

double LuminanceStdDev(const Image& image) {
  const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
  if (n == 0) return 0.0;
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double l = 0.299 * image.rgb[3 * i] + 0.587 * image.rgb[3 * i + 1] + 0.114 * image.rgb[3 * i + 2];
    sum += l;
    sum2 += l * l;
  }
  const double mean = sum / n;
  return std::sqrt(std::max(0.0, sum2 / n - mean * mean));
}

namespace {
void PngToMemory(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), length);
}
void PngFlush(png_structp) {}
}  // namespace

void WritePng(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw std::invalid_argument(path + ": image has inconsistent size");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) throw std::runtime_error(path + ": libpng init failed");
  std::string bytes;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error(path + ": PNG encoding failed");
  }
  png_set_write_fn(png, &bytes, PngToMemory, PngFlush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, const_cast<png_bytep>(image.rgb.data() + static_cast<std::size_t>(y) * image.width * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  common::WriteFileAtomic(path, bytes);
}

}  // namespace waco::render
