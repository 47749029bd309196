/** @file cvr/study.h
 * @brief The paper's trade-offs measured as one call each: a study renders a set of cases (grid x
 * view x method x blend x framebuffer x ...), compares each with the oracle (cvr/raycast.h) and
 * keeps one row of numbers per case, written as DIR/results.csv with SVG plots (src/study/study.c
 * rules T1-T9).
 * @code{.unparsed}
 * cvr/study.h — the paper's trade-offs measured as one call each: a study renders a set of
 * cases (grid x view x method x blend x framebuffer x ...), compares each with the oracle
 * (cvr/raycast.h) and keeps one row of numbers per case, written as DIR/results.csv with SVG
 * plots (src/study/study.c rules T1-T9).
 *
 * Kinds:
 *   methods    each method x blend x framebuffer against the oracle over a set of views: RGB
 *              RMSE, PSNR, max error, SSIM, fragments, lost fragments, primitives, and the
 *              sort / structures / render seconds of a new view. Plots: error against view
 *              angle per method (error_vs_view_u8.svg, error_vs_view_f32.svg) and error against
 *              the time of a new view (frontier.svg).
 *   precision  how the 8-bit pipeline loses what small cells contribute: a grid refined by
 *              factors (synthetic grids) with its transfer function at opacity scales and a
 *              constant extinction beside it (key "extinction", default 0.015, "none" for
 *              none; column opacity_tf), dither on/off and both product rules; per case the
 *              mean projected cell area in pixels, fragments, lost fragments and their
 *              fraction, saturated fragments, the RMSE of u8 against f32, u8 and f32 against
 *              the oracle, the light (8-bit steps) the u8 image lost and gained against f32
 *              and its fractions, the mean fragment contribution, and the signed u8 - f32 and
 *              u8 - oracle error per channel with min/median/max over the covered pixels
 *              (src/study/study_precision.c rules TP4-TP9). Plots: lost_fraction.svg,
 *              u8_error.svg, light_lost.svg, light_gained.svg, signed_error.svg against the
 *              projected cell area, light_vs_contribution.svg against the contribution.
 *   blend      linear, multipass (consistent and paper fits) and exact against the oracle as
 *              optical thickness grows: a single cell (box:2x2x2) and the given grid over
 *              opacity scales in decades; plot error against k = tau * d_max (blend_error.svg).
 *
 * Usage:
 *   cvr_study *s;  cvr_study_create(ctx, "methods", &s);
 *   cvr_study_set(s, "grid", "box:5x5x5");  cvr_study_set(s, "views", "6");  ...
 *   cvr_study_run(s, NULL, NULL);           // every case (or one shard), on `jobs` threads
 *   cvr_study_write(s, "out/methods");      // results.csv, study.txt, *.svg
 *   rows: cvr_study_num_rows / cvr_study_column / cvr_study_value;  cvr_study_destroy(s);
 * Options are text key/value pairs (cvr_study_help lists each kind's keys and defaults), so a
 * command line or a script maps onto them one to one. Results are the same bytes for any
 * `jobs`, `threads`, build and shard split, except the timing columns (names ending in "_s").
 * @endcode */
#ifndef CVR_STUDY_H
#define CVR_STUDY_H

#include "cvr/status.h"
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/** A study (opaque): its kind, options, cases and, after the run, one row per case. */
typedef struct cvr_study cvr_study;

/** A study of kind "methods", "precision" or "blend" with its default options. CVR_ERR_ARG for
 * an unknown kind (the message lists the kinds). The study keeps ctx's limits. */
cvr_status cvr_study_create(cvr_ctx *ctx, const char *kind, cvr_study **out);
/** Free a study; accepts NULL. */
void cvr_study_destroy(cvr_study *s); /* accepts NULL */
/** The study's kind ("methods", "precision", "blend"); NULL for NULL. */
const char *cvr_study_kind(const cvr_study *s);

/** Set option `key` to `value` (text, as on the command line). CVR_ERR_ARG for a key the kind
 * does not have or a value it cannot use (the message says which and why). */
cvr_status cvr_study_set(cvr_study *s, const char *key, const char *value);

/** A paragraph on what a kind measures and writes (static text); NULL for an unknown kind. */
const char *cvr_study_help(const char *kind);
/** The i-th option key of a kind (its own keys, then those every kind has), NULL past the last
 * or for an unknown kind; its help text (static, says the default), and in *arg (may be NULL)
 * the placeholder of its value ("N", "X,...", "FILE", ...). */
const char *cvr_study_key(const char *kind, size_t i);
/** The help text of cvr_study_key(kind, i) and, in *arg (may be NULL), its placeholder; NULL past
 * the last key or for an unknown kind. */
const char *cvr_study_key_help(const char *kind, size_t i, const char **arg);

/** Progress: called after each finished case (serialised, possibly from a worker thread). */
typedef void (*cvr_study_progress_fn)(void *user, size_t done, size_t total);

/** Run every case of the study, or those of the shard (option "shard" K/N: the cases whose index
 * i has i % N == K - 1), on option "jobs" threads. A case that cannot run is a row whose
 * "status" says why; the run itself fails only on what makes every case impossible (the grid
 * or the transfer function cannot be loaded, no memory). May be called once. */
cvr_status cvr_study_run(cvr_study *s, cvr_study_progress_fn progress, void *user);

/** Rows of the run, in case order: columns by index, values as they are written to the CSV
 * (numbers as `%.9g`, text unquoted). NULL outside the table. */
size_t cvr_study_num_rows(const cvr_study *s);
/** The number of columns of the table. */
size_t cvr_study_num_columns(const cvr_study *s);
/** The name of column `col` (the CSV header); NULL outside the table. */
const char *cvr_study_column(const cvr_study *s, size_t col);
/** The value in row `row`, column `col`, as written to the CSV; NULL outside the table. */
const char *cvr_study_value(const cvr_study *s, size_t row, size_t col);
/** Total cases of the whole study (all shards). */
size_t cvr_study_num_cases(const cvr_study *s);

/** Write DIR/results.csv, DIR/study.txt (what defines the study and the shard) and the plots;
 * the directory is created when missing (its parent must exist). CVR_ERR_IO naming the file. */
cvr_status cvr_study_write(cvr_study *s, const char *dir);

/** A short summary table of the results (malloc'd text in *out, the caller frees it). */
cvr_status cvr_study_summary(const cvr_study *s, char **out);

/** Join the shards in dirs[0..n) (each written by cvr_study_write) into outdir: checks that they
 * are shards of one study (same kind, options and case count, each shard once, every case
 * once) and writes results.csv, study.txt and the plots as an unsharded run would.
 * CVR_ERR_MISMATCH when they are not shards of one study, CVR_ERR_FORMAT / CVR_ERR_IO for
 * unreadable files. */
cvr_status cvr_study_merge(cvr_ctx *ctx, const char *const *dirs, size_t n, const char *outdir);

#ifdef __cplusplus
}
#endif
#endif
