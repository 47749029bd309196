/* method_fixture.h — helpers shared by the method tests (tests/test_method_*.c): the scene
 * (grid + TF + camera + framebuffer + raster + renderer), drawing and FNV-1a/64 hashing of the
 * 8-bit framebuffer, the golden-file check/regeneration (CVR_REGEN_GOLDEN=1, tests/golden/),
 * the thread-invariance loop, one-cell grids. Every helper asserts with cmocka; no checks are
 * made here that a test does not ask for. */
#ifndef CVR_METHOD_FIXTURE_H
#define CVR_METHOD_FIXTURE_H
#include <stddef.h>
#include <stdint.h>
#include "cvr.h"

typedef struct mf_scene {
    cvr_grid *g;
    cvr_camera cam;
    cvr_tf *tf;
    cvr_fb *fb;
    cvr_raster *ra;
    cvr_renderer *r;
} mf_scene;

/* View parameters of the given size and direction (everything else the defaults). */
cvr_view_params mf_view(int width, int height, double az, double el, double fov);
/* A synthetic grid from a spec (asserts success). */
cvr_grid *mf_synth(const char *spec);
/* Fit cam to g's bounds under vp (asserts success); returns the bounds' diagonal. */
double mf_camera_fit(const cvr_grid *g, const cvr_view_params *vp, cvr_camera *cam);
/* A renderer of method m on g (asserts success); with cam non-NULL its view is set (BFS-DFS). */
cvr_renderer *mf_renderer(cvr_ctx *ctx, cvr_grid *g, cvr_method_id m, const cvr_camera *cam);

/* Opens a scene on g (the scene owns g): camera fit, default TF ranged to the scalar, a
 * framebuffer of vp's size, raster with raster_threads, renderer of method m (renderer threads
 * set when threads >= 0), view set with the given order. */
void mf_scene_open(mf_scene *s, cvr_grid *g, const cvr_view_params *vp, cvr_fb_mode mode, cvr_method_id m,
                   int raster_threads, int threads, cvr_order_method order);
/* Clears to black, draws with tf (the scene's when NULL), stores the last draw's fragments in
 * *frags when non-NULL; returns mf_fb_hash of the framebuffer. */
uint64_t mf_scene_draw(mf_scene *s, const cvr_tf *tf, const cvr_render_opts *o, const uint8_t *sel, uint64_t *frags);
void mf_scene_close(mf_scene *s);

/* One draw's copy: the framebuffer's bytes (each NULL where the mode has no such buffer), the
 * raster's last stats and the renderer's counters; free with mf_drawn_free. */
typedef struct mf_drawn {
    uint8_t *u8;
    float *f32;
    cvr_raster_stats st;
    cvr_render_counters rc;
} mf_drawn;
/* Draws r with tf and o into a fresh w x h framebuffer of the mode (cleared to 0.05, 0.1, 0, 0)
 * through a raster of raster_threads with the debug flags (cvr__raster_debug: e.g.
 * CVR__DBG_REF_SETUP, the reference setup), and returns the copies. */
mf_drawn mf_draw_copy(cvr_renderer *r, const cvr_tf *tf, const cvr_render_opts *o, int w, int h, cvr_fb_mode mode,
                      int raster_threads, unsigned debug);
void mf_drawn_free(mf_drawn *d);

/* FNV-1a/64 of n bytes. */
uint64_t mf_fnv(const uint8_t *p, size_t n);
/* FNV-1a/64 of the 8-bit RGBA framebuffer (bottom row first); of the float one without it. */
uint64_t mf_fb_hash(const cvr_fb *fb);
/* Sum of the 8-bit R, G and B values of every pixel. */
uint64_t mf_fb_rgb_sum(const cvr_fb *fb);

/* A TF of two points with one colour and extinction tau (absolute range [0, 1]). */
cvr_tf *mf_tf_constant(const double rgb[3], double tau);
/* The 3-point relative TF {red, transparent blue, green} ranged to g's scalar. */
cvr_tf *mf_tf_three(const cvr_grid *g);

/* ---- one-cell grids (corner n at (n&1, n>>1&1, n>>2), binary order) ---- */
void mf_unit_cube(double c[8][3]);
/* Bottom square [0,2]^2 at z = 0, top [0.6,1.4]x[0.3,1.1] at z = 1.3: planar faces, no two
 * parallel except top and bottom. */
void mf_frustum(double c[8][3]);
void mf_affine(double c[8][3], const double m[3][3], const double t[3]);
/* 1 + 2x + 3y - z. */
double mf_lin_scalar(const double p[3]);
/* A 2x2x2-point grid with corners c; scalar scalar(c[n]), or the constant k when scalar is NULL. */
cvr_grid *mf_one_cell(double c[8][3], double (*scalar)(const double p[3]), double k);

/* ---- goldens ---- */
/* One golden scene: spec seen from (az, el, fov), drawn with these options (variant: depthless
 * only; overlap: splat only; 0 elsewhere). */
typedef struct mf_gcase {
    const char *name, *spec;
    double az, el, fov, opacity, intensity;
    int variant;
    double overlap;
} mf_gcase;
/* Renders every case with method m (raster_threads / threads as mf_scene_open) and checks its
 * "NAME HASH" line against tests/golden/<stem>.txt (run from the project root), or with
 * CVR_REGEN_GOLDEN=1 rewrites the file; label names the method in its header. */
void mf_goldens(const char *stem, const char *label, const mf_gcase *cases, size_t ncases, cvr_method_id m,
                int raster_threads, int threads);

/* Hash of one golden scene: spec seen from (az, el, fov) in a 61x47 8-bit framebuffer,
 * method m, raster_threads / threads as mf_scene_open, BFS-DFS order, drawn with ro. */
uint64_t mf_golden_hash(const char *spec, double az, double el, double fov, const cvr_render_opts *ro, cvr_method_id m,
                        int raster_threads, int threads);

/* ---- thread invariance ---- */
/* Hash of spec rendered with variant alt (0 or 1) at thread setting t (1..4). */
typedef uint64_t (*mf_threads_fn)(const char *spec, int alt, int t, void *ud);
/* For every spec and alt: the hashes at t = 2..4 equal the one at t = 1. */
void mf_threads_invariant(const char *const *specs, size_t nspecs, mf_threads_fn fn, void *ud);

/* ---- the NASA grids ---- */
/* Grid k (0 blunt fin, 1 post) with function 100 loaded, or NULL when its files are absent;
 * *name is the xyz file's name. */
cvr_grid *mf_nasa_grid(int k, const char **name);
#endif
