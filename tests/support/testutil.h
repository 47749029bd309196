/* testutil.h — small helpers shared by the cmocka tests: where the real data lives,
 * where the CLI is, running the CLI and capturing its output, temp files. */
#ifndef CVR_TESTUTIL_H
#define CVR_TESTUTIL_H
#include <stddef.h>

/* Directory of the NASA PLOT3D files: $CVR_DATA or ../shared/data. */
const char *tu_data_dir(void);
/* Full path of a data file in a static buffer per call slot (slot 0..3). */
const char *tu_data_path(int slot, const char *name);
/* 1 when the file exists and is readable. */
int tu_file_exists(const char *path);
/* Path of the CLI binary: $CVR_BUILD/cvr (CVR_BUILD defaults to "build"). */
const char *tu_cli(void);
/* Run a shell command; capture up to outsz-1 bytes of stdout+stderr into out (may be NULL).
 * Returns the exit status, or 128+signal when killed by a signal, or -1 on failure. */
int tu_run(const char *cmd, char *out, size_t outsz);
/* Run the CLI as `cvr ARGS` in tu_tmpdir() (files named relative to it; the CLI's path made
 * absolute first), its stdout+stderr into out as tu_run's; the exit status as tu_run's, -1 when
 * the working directory is unknown. */
int tu_cli_run(const char *args, char *out, size_t outsz);
/* A fresh temporary directory for this process (created once): $TMPDIR/cvrtest.XXXXXX ($TMPDIR
 * defaults to /tmp), removed with its contents when the process exits (T2, testutil.c). */
const char *tu_tmpdir(void);
/* Read a whole file into a malloc'd buffer with a NUL after the bytes (*len excludes it);
 * returns NULL on failure. */
unsigned char *tu_read_file(const char *path, size_t *len);
/* Write a buffer to a file; returns 0 on success. */
int tu_write_file(const char *path, const void *data, size_t len);
/* T1: the stride of a test's exhaustive sweeps over inputs (1 = every case): $CVR_TEST_THIN,
 * 1..1000. `make tsan` sets 8 — ThreadSanitizer looks for races, and these sweeps are
 * single-threaded arithmetic and parsing that run in full in every other build (ASan/UBSan
 * included); under TSan they cost most of its time. */
int tu_thin(void);
/* T1b: the stride of sweeps that run the CLI once per case: $CVR_TEST_THIN_RUNS (1..1000), else
 * tu_thin(). `make sanitize` sets 3: each run is a process that pays ASan's start-up and leak
 * check (test_cli_render_options: ~2,400 runs, 70 s of CI's ASan step); gcc and clang run all. */
int tu_thin_runs(void);
/* T3: a test file that starts threads — itself, through the library (cvr_renderer_set_threads,
 * raster or oracle threads), or by running the CLI, whose --threads default is every core —
 * says so with this line at file scope, next to its includes:
 *     TU_STARTS_THREADS;
 * `make tsan` in CI (TEST_SET=threaded) runs only the files that say it; every other file runs
 * under ASan + UBSan and in the gcc and clang builds. The gcc build's `make test` watches
 * pthread_create (tests/support/thread_watch.c) and fails an unmarked test that starts one. */
#define TU_STARTS_THREADS extern int tu_starts_threads_marker
#endif
