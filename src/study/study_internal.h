/* study_internal.h — what the study kinds (study_methods.c, study_precision.c, study_blend.c)
 * share with the driver (study.c: options, cases, threads, shards, rows, CSV, merge) and the
 * rendering helpers (study_render.c). */
#ifndef CVR_STUDY_INTERNAL_H
#define CVR_STUDY_INTERNAL_H
#include "cvr/study.h"
#include "cvr/grid.h"
#include "cvr/method.h"
#include "cvr/metrics.h"
#include "cvr/raster.h"
#include "cvr/transfer.h"
#include "cvr/view.h"
#include "cvr/multiblock.h"
#include <pthread.h>
#include <stddef.h>
#include <stdint.h>

/* An option key: its name, its type, its default text and its help line. */
typedef enum cvr__key_type {
    CVR__KEY_TEXT,    /* any text (a path, a grid spec, a caption) */
    CVR__KEY_INT,     /* an integer in [lo, hi] */
    CVR__KEY_DOUBLE,  /* a finite number > 0 */
    CVR__KEY_DOUBLES, /* a comma list of finite numbers > 0 */
    CVR__KEY_INTS,    /* a comma list of integers in [lo, hi] */
    CVR__KEY_NAMES,   /* a comma list of names from `names` (comma separated) */
    CVR__KEY_RANGE,   /* A or A0:A1:STEP (degrees), STEP > 0, at most 10000 values */
    CVR__KEY_SIZE,    /* WxH, each 1..16384 */
    CVR__KEY_SHARD,   /* K/N, 1 <= K <= N <= 100000 */
    CVR__KEY_NUMBER   /* any finite number (an angle) */
} cvr__key_type;

typedef struct cvr__key {
    const char *name;
    cvr__key_type type;
    const char *def;   /* default text (NULL: unset) */
    long lo, hi;       /* INT, INTS bounds */
    const char *names; /* NAMES: the allowed names, comma separated */
    const char *help;  /* help text after the option */
} cvr__key;

typedef struct cvr__study_worker {
    cvr_ctx *ctx; /* the worker's own context (the study's limits) */
} cvr__study_worker;

struct cvr_study;
typedef struct cvr__study_kind {
    const char *name;
    const char *about;               /* one paragraph for the help */
    const cvr__key *keys;            /* kind's own keys, ending with {NULL} */
    const char *const *columns;      /* NULL-terminated; "case" first, then parameters, "status" */
    /* Enumerate the cases from the options: set s->ncases and s->nunits (each unit a contiguous
     * range of cases sharing work, such as one oracle image); errors are option errors. */
    cvr_status (*plan)(struct cvr_study *s);
    /* Run unit u: fill the rows of its cases that the shard wants (cvr__study_wanted). Returns
     * non-OK only for what stops the study (no memory); per-case failures are row statuses. */
    cvr_status (*run_unit)(struct cvr_study *s, cvr__study_worker *w, size_t u);
    /* First case of unit u and its count. */
    void (*unit_cases)(const struct cvr_study *s, size_t u, size_t *first, size_t *count);
    /* Write the plots of the table into dir. */
    cvr_status (*plots)(struct cvr_study *s, const char *dir);
    const char *const *group;        /* summary: the columns that name a series (NULL-terminated) */
    const char *const *measures;     /* summary: the columns averaged per series */
} cvr__study_kind;

/* A loaded grid with its own transfer function bound to its scalar range: one grid (g) or, for a
 * PLOT3D multi-grid file, every block of it (mb, g NULL; rule TG1 of study_render.c). */
typedef struct cvr__study_grid {
    char *label;   /* the spec as given or refined ("box:9x9x9"), or the XYZ file name */
    int refine;    /* 1 as given */
    cvr_grid *g;   /* NULL when it could not be loaded (*error says why) or for multi-block input */
    cvr_multiblock *mb; /* TG1: every block of a multi-grid file (interfaces found at load), else NULL */
    cvr_tf *tf;
    char *error;
} cvr__study_grid;
/* TG1: the grid's cells (every block's), bounds, scalar range and default unit distance (the
 * bounding-box diagonal / 8 of the whole grid); 0 / zeros / 1 when nothing is loaded. */
size_t cvr__study_grid_cells(const cvr__study_grid *G);
void cvr__study_grid_bounds(const cvr__study_grid *G, double lo[3], double hi[3]);
void cvr__study_grid_range(const cvr__study_grid *G, double *lo, double *hi);
double cvr__study_grid_unit(const cvr__study_grid *G);
int cvr__study_grid_loaded(const cvr__study_grid *G); /* g or mb there */

#define CVR__STUDY_MAX_KEYS 40
#define CVR__STUDY_MAX_OUTS 32
struct cvr_study {
    cvr_ctx *ctx;
    const cvr__study_kind *kind;
    const cvr__key *keyv[CVR__STUDY_MAX_KEYS]; /* common keys then the kind's */
    char *val[CVR__STUDY_MAX_KEYS];            /* current text of each key (NULL unset) */
    int set_by_user[CVR__STUDY_MAX_KEYS];
    size_t nkeys;
    size_t ncols;
    size_t ncases, nunits;
    int shard_k, shard_n, jobs, threads;
    char **cell;         /* ncases * ncols values (NULL = not run) */
    unsigned char *have; /* ncases: 1 when the row was run */
    int ran;
    /* per kind */
    cvr__study_grid *grids;
    size_t ngrids;
    void *plan_data;     /* the kind's plan: one block without pointers (freed with free()) */
    /* F3 (study.c): the names cvr_study_write wrote into the folder, for its marker */
    char outs[CVR__STUDY_MAX_OUTS][64];
    size_t nouts;
};

/* Options (study_table.c) */
extern const cvr__key cvr__study_common_keys[]; /* the keys every kind has, ending with {NULL} */
char *cvr__study_dup(const char *s);             /* malloc'd copy, NULL without memory */
long cvr__study_key_index(const cvr_study *s, const char *key); /* -1 when the kind has no such key */
/* CVR_OK when v is a value key k can take, else CVR_ERR_ARG with the reason */
cvr_status cvr__study_check_value(cvr_ctx *ctx, const char *kind, const cvr__key *k, const char *v);
const char *cvr__study_opt(const cvr_study *s, const char *key);      /* NULL when unset */
int cvr__study_opt_set(const cvr_study *s, const char *key);          /* given by the user */
long cvr__study_opt_int(const cvr_study *s, const char *key);
double cvr__study_opt_double(const cvr_study *s, const char *key);    /* 0 when unset */
/* Parsed lists into malloc'd arrays (*out freed by the caller); 0 items for an unset key. */
cvr_status cvr__study_opt_doubles(cvr_study *s, const char *key, double **out, size_t *n);
cvr_status cvr__study_opt_range(cvr_study *s, const char *key, double **out, size_t *n);
/* NAMES: the chosen names as indices into the kind's `names` list. */
cvr_status cvr__study_opt_names(cvr_study *s, const char *key, int **out, size_t *n);
void cvr__study_opt_size(const cvr_study *s, int *w, int *h);

/* Grids: load the options' grid (refined by each factor of `refine`, NULL = as given) with their
 * transfer functions into s->grids. A grid that cannot be refined or loaded gets an error text
 * (its cases become rows with that status); the TF failing stops the study. */
cvr_status cvr__study_load_grids(cvr_study *s, const int *refine, size_t nrefine, int add_single_cell);

/* Rows */
int cvr__study_wanted(const cvr_study *s, size_t c); /* in this shard */
void cvr__study_text(cvr_study *s, size_t c, const char *col, const char *text);
void cvr__study_num(cvr_study *s, size_t c, const char *col, double v);  /* T2: %.9g */
void cvr__study_int(cvr_study *s, size_t c, const char *col, uint64_t v);
void cvr__study_fail(cvr_study *s, size_t c, const char *status); /* status column */
long cvr__study_col_index(const cvr_study *s, const char *col);

/* Output files (study_output.c, F3): data[len] as dir/name through the safe writer
 * (core/file_write.h), the name kept in s->outs for the folder's marker. name is a plain file
 * name: no '/', not "." or "..", not the marker, under 64 bytes (cvr__study_plain_name);
 * cvr__study_written says whether this write already listed it. */
#define CVR__STUDY_MARKER ".cvr-study"
cvr_status cvr__study_put_file(cvr_study *s, const char *dir, const char *name, const void *data, size_t len);
int cvr__study_plain_name(const char *name);
int cvr__study_written(const cvr_study *s, const char *name);

/* Plots: one series per distinct value of the `series` columns (joined by " "), points (xcol,
 * ycol) of the rows whose status is "ok", sorted by x when sort_x; written to dir/file. */
cvr_status cvr__study_plot(cvr_study *s, const char *dir, const char *file, const char *title,
                           const char *xcol, const char *xlabel, const char *ycol, const char *ylabel,
                           const char *const *series, int xlog, int ylog, int markers_only, int sort_x,
                           const char *only_col, const char *only_val);

/* Rendering (study_render.c) */
typedef struct cvr__render_spec {
    cvr_method_id method;
    cvr_blend_mode blend;
    cvr_multipass_fit fit;
    cvr_fb_mode fb;
    int dither;
    cvr_product_rule product;
    double opacity, unit_distance; /* unit <= 0: the grid's default */
    cvr_order_method order;
    int threads;
    cvr_vertex_colour vertex_colour; /* 0 (zeroed spec): the paper's mean rule */
    int b7_off;                      /* 1: rule B7 off (hook H7, renderer_hooks.h); 0 (zeroed spec): on */
} cvr__render_spec;
typedef struct cvr__render_out {
    cvr_image u8, f32;           /* the buffers there are (zeroed otherwise) */
    cvr_raster_stats stats;      /* of the draw */
    cvr_render_counters counters;
    cvr_render_timings timings;
} cvr__render_out;
/* The blends a study names (a NAMES key's list and its indices): linear, multipass (the consistent
 * fit), multipass-paper, exact. */
#define CVR__STUDY_BLEND_NAMES "linear,multipass,multipass-paper,exact"
/* The projection methods by cvr_method_id, as a NAMES key's list. */
#define CVR__STUDY_METHOD_NAMES "depthless,faces-depth,splat,incoherent,tetra"
extern const char *const cvr__study_blend_names[4];
/* A case's spec with the defaults every kind shares: blend and fit from a CVR__STUDY_BLEND_NAMES
 * index, the 8-bit framebuffer, no dither, the rounding product rule, the mean vertex rule,
 * BFS+DFS order and the study's per-case threads; the kind sets what it varies after. */
void cvr__study_spec(const cvr_study *s, cvr__render_spec *sp, int method, int blend, double opacity,
                     double unit_distance);
/* Render one case of grid G (one grid or every block, TG1) with the paper's pipeline and tf; on
 * error the ctx's message says why. */
cvr_status cvr__study_render(cvr_ctx *ctx, const cvr__study_grid *G, const cvr_tf *tf, const cvr_camera *cam,
                             const cvr__render_spec *spec, cvr__render_out *out);
void cvr__render_out_free(cvr__render_out *o);
/* The oracle image (cvr_raycast_render, or cvr_multiblock_raycast_render over every block) with
 * the same opacity and unit distance. */
cvr_status cvr__study_oracle(cvr_ctx *ctx, const cvr__study_grid *G, const cvr_tf *tf, const cvr_camera *cam,
                             double opacity, double unit_distance, int threads, cvr_image *out);
/* A unit's truth: the camera of the options' size at (az, el) over grid G and the oracle image
 * with the unit's opacity. Non-OK when the unit's cases cannot run: *why (why_size bytes) then
 * says so ("grid: ...", "oracle: STATUS: ..."), and CVR_ERR_NOMEM stops the study. */
cvr_status cvr__study_unit_truth(cvr_study *s, cvr__study_worker *w, const cvr__study_grid *G, double az, double el,
                                 double opacity, double unit_distance, cvr_camera *cam, cvr_image *truth, char *why,
                                 size_t why_size);
/* The status column of a case that failed with st: "STATUS: the context's message". */
void cvr__study_fail_status(cvr_study *s, size_t c, cvr_ctx *ctx, cvr_status st);
/* Camera of the options' size at (azimuth, elevation). */
cvr_status cvr__study_camera(cvr_ctx *ctx, const cvr__study_grid *G, int w, int h, double az, double el,
                             cvr_camera *cam);

extern const cvr__study_kind cvr__study_methods;
extern const cvr__study_kind cvr__study_precision;
extern const cvr__study_kind cvr__study_blend;

#endif
