/* study.c — the study driver (cvr/study.h): option keys, cases and units, the worker threads and
 * shards, the table of rows, results.csv and study.txt, the output folder (F1-F3: a marker, a
 * lock, study.txt last), merging shards (T6, T7: never over a shard), the summary.
 * Rules:
 *   T1 Cases are numbered 0..ncases-1 by the kind's plan in a fixed nesting order; a unit is a
 *      contiguous range of cases that share work (one oracle image). Shard K/N runs the cases
 *      with index i % N == K - 1; a unit runs when any of its cases is wanted, and fills only
 *      the wanted rows.
 *   T2 Numbers are written as %.9g in the C locale ('.' decimal point whatever the host's
 *      locale: rule C1 of core/locale_c.c, in study_table.c, which also reads option values,
 *      the summary's and the plots' numbers that way); integers as %llu; non-finite numbers as
 *      "nan", "inf", "-inf".
 *   T3 jobs threads take units in increasing order from a shared counter; each unit writes
 *      only its own rows and uses its own context, so the table is the same for any jobs
 *      value. Progress is reported per case done, serialised by a mutex.
 *   T4 CSV: a header row, then one row per case run, in case order; a text field is quoted
 *      ("...", quotes doubled) when it holds a comma, a quote, a newline or leading/trailing
 *      space. Timing columns end in "_s" and are the only ones that vary between runs.
 *   T5 study.txt: "cvr-study 1", "kind K", "cases N", "shard K/N", then "option KEY=VALUE"
 *      for every key that defines the cases (all but jobs, threads, shard and command) in key
 *      order, then "command TEXT", then the summary table (S1, study_table.c), each line after
 *      "summary ". Shards of one study have the same "option" lines; merge reads only the lines
 *      named here before "summary" and ignores the rest.
 *   T6 Merge: every directory's study.txt must agree (T5), the shards must be distinct and
 *      the rows must cover every case exactly once with the same header; the merged table is
 *      written as an unsharded run (shard 1/1), the command line "cvr study merge ...". */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE /* flock (F2): on Linux, the BSDs and macOS */
#include "study/study_internal.h"
#include "study/plot_svg.h"
#include "core/ctx_internal.h"
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <dirent.h>
#include <fcntl.h>
#include <unistd.h>
#include "core/file_write.h"

static const cvr__study_kind *const kinds[] = {&cvr__study_methods, &cvr__study_precision, &cvr__study_blend};
#define NKINDS (sizeof kinds / sizeof kinds[0])

static const cvr__study_kind *find_kind(const char *name)
{
    for (size_t i = 0; name && i < NKINDS; i++)
        if (!strcmp(kinds[i]->name, name)) return kinds[i];
    return NULL;
}

/* ---- handle ---- */

cvr_status cvr_study_create(cvr_ctx *ctx, const char *kind, cvr_study **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_study_create: NULL out");
    *out = NULL;
    const cvr__study_kind *k = find_kind(kind);
    if (!k) return cvr__error(ctx, CVR_ERR_ARG, "study: unknown kind '%s' (expected methods, precision or blend)", kind ? kind : "(null)");
    cvr_study *s = calloc(1, sizeof *s);
    if (!s) return cvr__error(ctx, CVR_ERR_NOMEM, "study: out of memory");
    s->ctx = ctx;
    s->kind = k;
    for (const cvr__key *p = k->keys; p->name; p++) s->keyv[s->nkeys++] = p;
    for (const cvr__key *p = cvr__study_common_keys; p->name; p++) s->keyv[s->nkeys++] = p;
    for (size_t i = 0; i < s->nkeys; i++) {
        if (s->keyv[i]->def && !(s->val[i] = cvr__study_dup(s->keyv[i]->def))) {
            cvr_study_destroy(s);
            return cvr__error(ctx, CVR_ERR_NOMEM, "study: out of memory");
        }
    }
    while (k->columns[s->ncols]) s->ncols++;
    *out = s;
    return CVR_OK;
}

void cvr_study_destroy(cvr_study *s)
{
    if (!s) return;
    for (size_t i = 0; i < s->nkeys; i++) free(s->val[i]);
    if (s->cell)
        for (size_t i = 0; i < s->ncases * s->ncols; i++) free(s->cell[i]);
    free(s->cell);
    free(s->have);
    for (size_t i = 0; i < s->ngrids; i++) {
        free(s->grids[i].label);
        free(s->grids[i].error);
        cvr_grid_destroy(s->grids[i].g);
        cvr_multiblock_destroy(s->grids[i].mb);
        cvr_tf_destroy(s->grids[i].tf);
    }
    free(s->grids);
    free(s->plan_data);
    free(s);
}

const char *cvr_study_kind(const cvr_study *s) { return s ? s->kind->name : NULL; }

cvr_status cvr_study_set(cvr_study *s, const char *key, const char *value)
{
    if (!s || !key || !value) return cvr__error(s ? s->ctx : NULL, CVR_ERR_ARG, "cvr_study_set: NULL argument");
    if (s->ran) return cvr__error(s->ctx, CVR_ERR_STATE, "study %s: options cannot change after the run", s->kind->name);
    long i = cvr__study_key_index(s, key);
    if (i < 0) return cvr__error(s->ctx, CVR_ERR_ARG, "study %s: no option --%s (see cvr help study)", s->kind->name, key);
    cvr_status st = cvr__study_check_value(s->ctx, s->kind->name, s->keyv[i], value);
    if (st) return st;
    char *d = cvr__study_dup(value);
    if (!d) return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    free(s->val[i]);
    s->val[i] = d;
    s->set_by_user[i] = 1;
    return CVR_OK;
}

const char *cvr_study_help(const char *kind)
{
    const cvr__study_kind *k = find_kind(kind);
    return k ? k->about : NULL;
}

/* The i-th key of a kind: the kind's own keys, then the common ones. */
static const cvr__key *kind_key(const cvr__study_kind *k, size_t i)
{
    size_t n = 0;
    while (k->keys[n].name) n++;
    if (i < n) return &k->keys[i];
    i -= n;
    size_t m = 0;
    while (cvr__study_common_keys[m].name) m++;
    return i < m ? &cvr__study_common_keys[i] : NULL;
}

const char *cvr_study_key(const char *kind, size_t i)
{
    const cvr__study_kind *k = find_kind(kind);
    const cvr__key *key = k ? kind_key(k, i) : NULL;
    return key ? key->name : NULL;
}

const char *cvr_study_key_help(const char *kind, size_t i, const char **arg)
{
    const cvr__study_kind *k = find_kind(kind);
    const cvr__key *key = k ? kind_key(k, i) : NULL;
    if (arg) {
        static const char *const argname[] = {"TEXT", "N", "X", "X,...", "N,...", "NAME,...", "A0:A1:STEP", "WxH", "K/N", "DEG"};
        *arg = key ? argname[key->type] : NULL;
        if (key && key->type == CVR__KEY_TEXT && (!strcmp(key->name, "xyz") || !strcmp(key->name, "q") ||
                                                  !strcmp(key->name, "tf")))
            *arg = "FILE";
        if (key && !strcmp(key->name, "grid")) *arg = "SPEC";
        if (key && !strcmp(key->name, "preset")) *arg = "NAME";
    }
    return key ? key->help : NULL;
}

/* ---- running ---- */

typedef struct run_shared {
    cvr_study *s;
    pthread_mutex_t mu;
    size_t next_unit, done, total;
    cvr_status fatal;
    char fatal_msg[CVR__MSG_MAX];
    cvr_study_progress_fn progress;
    void *user;
} run_shared;

static size_t wanted_in_unit(const cvr_study *s, size_t u)
{
    size_t first, count, w = 0;
    s->kind->unit_cases(s, u, &first, &count);
    for (size_t c = first; c < first + count; c++) w += (size_t)cvr__study_wanted(s, c);
    return w;
}

static void *worker_main(void *arg)
{
    run_shared *R = arg;
    cvr__study_worker w = {NULL};
    cvr_limits lim;
    cvr_status st = cvr_ctx_create(&w.ctx);
    if (st == CVR_OK) {
        cvr_ctx_get_limits(R->s->ctx, &lim);
        cvr_ctx_set_limits(w.ctx, &lim);
    }
    for (;;) {
        pthread_mutex_lock(&R->mu);
        if (st && !R->fatal) {
            R->fatal = st;
            snprintf(R->fatal_msg, sizeof R->fatal_msg, "study: out of memory");
        }
        size_t u = R->next_unit;
        while (u < R->s->nunits && !wanted_in_unit(R->s, u)) u++;
        R->next_unit = u + 1;
        int stop = R->fatal || u >= R->s->nunits;
        pthread_mutex_unlock(&R->mu);
        if (stop) break;
        st = R->s->kind->run_unit(R->s, &w, u);
        size_t n = wanted_in_unit(R->s, u);
        pthread_mutex_lock(&R->mu);
        if (st && !R->fatal) {
            R->fatal = st;
            snprintf(R->fatal_msg, sizeof R->fatal_msg, "%s", cvr_ctx_errmsg(w.ctx));
        }
        R->done += n;
        if (R->progress) R->progress(R->user, R->done, R->total);
        pthread_mutex_unlock(&R->mu);
        st = CVR_OK;
    }
    cvr_ctx_destroy(w.ctx);
    return NULL;
}

cvr_status cvr_study_run(cvr_study *s, cvr_study_progress_fn progress, void *user)
{
    if (!s) return cvr__error(NULL, CVR_ERR_ARG, "cvr_study_run: NULL study");
    if (s->ran) return cvr__error(s->ctx, CVR_ERR_STATE, "study %s: already run", s->kind->name);
    s->ran = 1;
    const char *sh = cvr__study_opt(s, "shard");
    if (!sh || sscanf(sh, "%d/%d", &s->shard_k, &s->shard_n) != 2) s->shard_k = s->shard_n = 1;
    s->jobs = (int)cvr__study_opt_int(s, "jobs");
    if (s->jobs < 1) s->jobs = 1;
    s->threads = cvr__study_opt(s, "threads") ? (int)cvr__study_opt_int(s, "threads") : (s->jobs > 1 ? 1 : 0);
    if (cvr__study_opt(s, "xyz") && cvr__study_opt_set(s, "grid"))
        return cvr__error(s->ctx, CVR_ERR_ARG, "study %s: give one of --grid and --xyz", s->kind->name);
    if (!cvr__study_opt(s, "xyz") && (cvr__study_opt(s, "q") || cvr__study_opt(s, "function")))
        return cvr__error(s->ctx, CVR_ERR_ARG, "study %s: --q and --function apply to --xyz grids only", s->kind->name);
    cvr_status st = s->kind->plan(s);
    if (st) return st;
    if (s->ncases == 0) return cvr__error(s->ctx, CVR_ERR_ARG, "study %s: the options give no cases", s->kind->name);
    if (s->ncases > ((size_t)1 << 24) / (s->ncols ? s->ncols : 1))
        return cvr__error(s->ctx, CVR_ERR_LIMIT, "study %s: %zu cases is more than this study handles", s->kind->name,
                          s->ncases);
    s->cell = calloc(s->ncases * s->ncols, sizeof *s->cell);
    s->have = calloc(s->ncases, 1);
    if (!s->cell || !s->have) return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    run_shared R;
    memset(&R, 0, sizeof R);
    R.s = s;
    R.progress = progress;
    R.user = user;
    for (size_t c = 0; c < s->ncases; c++) R.total += (size_t)cvr__study_wanted(s, c);
    pthread_mutex_init(&R.mu, NULL);
    int jobs = s->jobs;
    if ((size_t)jobs > s->nunits) jobs = (int)s->nunits;
    pthread_t th[256];
    int started = 0;
    for (int i = 1; i < jobs; i++) {
        if (pthread_create(&th[started], NULL, worker_main, &R)) break;
        started++;
    }
    worker_main(&R);
    for (int i = 0; i < started; i++) pthread_join(th[i], NULL);
    pthread_mutex_destroy(&R.mu);
    if (R.fatal) return cvr__error(s->ctx, R.fatal, "%s", R.fatal_msg);
    /* every wanted row has its case number (a kind leaving one out is a bug: fill it) */
    for (size_t c = 0; c < s->ncases; c++)
        if (cvr__study_wanted(s, c)) {
            cvr__study_int(s, c, "case", c);
            long si = cvr__study_col_index(s, "status");
            if (si >= 0 && !s->cell[c * s->ncols + (size_t)si]) cvr__study_fail(s, c, "not run");
        }
    return CVR_OK;
}

/* ---- files ---- */

static void csv_field(FILE *f, const char *v)
{
    if (!v) v = "";
    size_t n = strlen(v);
    int q = strpbrk(v, ",\"\n\r") != NULL || (n && (v[0] == ' ' || v[n - 1] == ' '));
    if (!q) {
        fputs(v, f);
        return;
    }
    fputc('"', f);
    for (const char *p = v; *p; p++) {
        if (*p == '"') fputc('"', f);
        fputc(*p, f);
    }
    fputc('"', f);
}

static int defining_key(const char *name)
{
    return strcmp(name, "jobs") && strcmp(name, "threads") && strcmp(name, "shard") && strcmp(name, "command");
}

/* T4 / T5: results.csv or study.txt as text in a malloc'd buffer (*out, *len). */
static cvr_status make_text(cvr_study *s, int csv, char **out, size_t *len)
{
    *out = NULL;
    *len = 0;
    FILE *f = open_memstream(out, len);
    if (!f) return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    if (csv) { /* T4 */
        for (size_t i = 0; i < s->ncols; i++) {
            if (i) fputc(',', f);
            csv_field(f, s->kind->columns[i]);
        }
        fputc('\n', f);
        for (size_t c = 0; c < s->ncases; c++) {
            if (!s->have[c]) continue;
            for (size_t i = 0; i < s->ncols; i++) {
                if (i) fputc(',', f);
                csv_field(f, s->cell[c * s->ncols + i]);
            }
            fputc('\n', f);
        }
    } else { /* T5 */
        fprintf(f, "cvr-study 1\nkind %s\ncases %zu\nshard %d/%d\n", s->kind->name, s->ncases, s->shard_k, s->shard_n);
        for (size_t i = 0; i < s->nkeys; i++)
            if (defining_key(s->keyv[i]->name) && s->val[i]) fprintf(f, "option %s=%s\n", s->keyv[i]->name, s->val[i]);
        const char *cmd = cvr__study_opt(s, "command");
        fprintf(f, "command %s\n", cmd ? cmd : "");
        char *sum = NULL; /* S1: the summary table, each line after "summary " */
        if (cvr_study_summary(s, &sum) != CVR_OK) {
            fclose(f);
            free(*out);
            *out = NULL;
            return CVR_ERR_NOMEM; /* the summary set the context's message */
        }
        for (char *line = sum; *line;) {
            size_t n = strcspn(line, "\n");
            fprintf(f, "summary %.*s\n", (int)n, line);
            line += n + (line[n] == '\n');
        }
        free(sum);
    }
    int bad = ferror(f);
    if (fclose(f) || bad || !*out) {
        free(*out);
        *out = NULL;
        return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    }
    return CVR_OK;
}

/* ---- the study folder ----
 * F1 A study writes only into a folder it may own: one that does not exist (it is created, its
 *    parent must exist), an empty one, or one holding the marker MARKER (".cvr-study") that a
 *    study made there before. Anything else (a user's folder with files, a marker that is not
 *    one) is refused before anything is written, CVR_ERR_IO "DIR: ...".
 * F2 The marker is the folder's lock: the writer holds flock(LOCK_EX | LOCK_NB) on it for the
 *    whole write (an open file description lock, so two threads of one process exclude each
 *    other too). A second study into a locked folder is refused ("another study is writing
 *    into DIR") and writes nothing. A folder without a marker gets one by O_CREAT | O_EXCL (of two
 *    studies racing for an empty folder, one creates it and both then race for the lock). The
 *    marker is never renamed or removed, so every study locks the same file; it is rewritten in
 *    place: "cvr-study-folder 1", then "file NAME" for each file of the last write.
 * F3 Under the lock, in this order: study.txt is removed (a folder without it is not a complete
 *    study); results.csv and the plots are written, each through the safe writer (a unique
 *    temporary in the folder, fsync, rename: core/file_write.c W1-W4); the files the marker lists
 *    from an earlier write that this one did not write are removed (only plain names the marker
 *    lists: never a user's file); the marker lists this write's files; study.txt is written
 *    last. A write that fails leaves no study.txt and a marker listing both writes' files. */
#define MARKER CVR__STUDY_MARKER
#define MARKER_MAGIC "cvr-study-folder 1\n"

static cvr_status folder_error(cvr_ctx *ctx, const char *dir, const char *what, int err)
{
    char eb[128];
    return cvr__error(ctx, CVR_ERR_IO, "%s: %s: %s", dir, what, cvr__strerror(err, eb, sizeof eb));
}

/* 1 when the folder has no entry but ., .. and the marker (one another study created since this
 * one looked for it: F2's race, settled by O_EXCL then the lock), 0 when it has one, -1 (errno)
 * when unreadable. */
static int folder_empty(const char *dir, char *first, size_t cap)
{
    DIR *d = opendir(dir);
    if (!d) return -1;
    int empty = 1;
    struct dirent *e;
    while (empty && (e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..") && strcmp(e->d_name, MARKER)) {
            empty = 0;
            snprintf(first, cap, "%s", e->d_name);
        }
    closedir(d);
    return empty;
}

/* F1, F2: the locked marker of dir in *fd; its text (the earlier write's list) in *old. */
static cvr_status folder_lock(cvr_ctx *ctx, const char *dir, const char *mpath, int *fd, char **old)
{
    *fd = -1;
    *old = NULL;
    if (mkdir(dir, 0777) && errno != EEXIST) return folder_error(ctx, dir, "cannot create the directory", errno);
    struct stat sb;
    if (stat(dir, &sb)) return folder_error(ctx, dir, "cannot read the directory", errno);
    if (!S_ISDIR(sb.st_mode)) return cvr__error(ctx, CVR_ERR_IO, "%s: not a directory (a study writes a folder)", dir);
    int m = -1;
    for (int attempt = 0; m < 0 && attempt < 10; attempt++) {
        m = open(mpath, O_RDWR | O_CLOEXEC | O_NOFOLLOW);
        if (m >= 0 || errno != ENOENT) break;
        char first[300] = "";
        int e = folder_empty(dir, first, sizeof first);
        if (e < 0) return folder_error(ctx, dir, "cannot read the directory", errno);
        if (!e) {
            /* F1: a study makes the marker before any other file, so files without a marker may
             * be those of a study that made it after our open above: look once more */
            m = open(mpath, O_RDWR | O_CLOEXEC | O_NOFOLLOW);
            if (m >= 0 || errno != ENOENT) break;
            return cvr__error(ctx, CVR_ERR_IO,
                              "%s: the folder is not empty (it holds '%s') and no study wrote it (no %s): a study "
                              "writes only into a new or empty folder or one it made before; nothing was written",
                              dir, first, MARKER);
        }
        m = open(mpath, O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0666);
        if (m < 0 && errno != EEXIST) break; /* EEXIST: another study made it just now; open that */
    }
    if (m < 0) return folder_error(ctx, mpath, "cannot open the study folder's marker", errno);
    if (fstat(m, &sb) || !S_ISREG(sb.st_mode)) {
        close(m);
        return cvr__error(ctx, CVR_ERR_IO, "%s: not a study folder's marker (not a regular file)", mpath);
    }
    if (flock(m, LOCK_EX | LOCK_NB)) {
        int e = errno;
        close(m);
        if (e == EWOULDBLOCK || e == EAGAIN)
            return cvr__error(ctx, CVR_ERR_IO,
                              "%s: another study is writing into this folder (it holds the lock on %s); nothing was "
                              "written",
                              dir, MARKER);
        return folder_error(ctx, mpath, "cannot lock the study folder", e);
    }
    /* the earlier write's list (at most 64 KiB: a marker lists a few dozen names) */
    size_t cap = 65536, n = 0;
    char *t = malloc(cap + 1);
    if (!t) {
        close(m);
        return cvr__error(ctx, CVR_ERR_NOMEM, "study: out of memory");
    }
    for (;;) {
        ssize_t r = pread(m, t + n, cap - n, (off_t)n);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) {
            int e = errno;
            free(t);
            close(m);
            return folder_error(ctx, mpath, "cannot read", e);
        }
        if (r == 0 || (n += (size_t)r) == cap) break;
    }
    t[n] = '\0';
    if (n && strncmp(t, MARKER_MAGIC, strlen(MARKER_MAGIC))) {
        free(t);
        close(m);
        return cvr__error(ctx, CVR_ERR_IO, "%s: not a study folder's marker (it does not start with '%.18s'); nothing "
                          "was written", mpath, MARKER_MAGIC);
    }
    *fd = m;
    *old = t;
    return CVR_OK;
}

/* F2: the marker rewritten in place with this write's files and, with keep_old, the earlier
 * list's too (a failed write). Best effort after a failure; its own failure is an error. */
static cvr_status marker_rewrite(cvr_study *s, int fd, const char *mpath, const char *old, int keep_old)
{
    char *t = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&t, &len);
    if (!f) return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    fputs(MARKER_MAGIC, f);
    for (size_t i = 0; i < s->nouts; i++) fprintf(f, "file %s\n", s->outs[i]);
    for (const char *p = keep_old ? old : NULL; p && *p;) {
        const char *nl = strchr(p, '\n');
        size_t ll = nl ? (size_t)(nl - p) : strlen(p);
        char name[64];
        if (ll > 5 && ll - 5 < sizeof name && !strncmp(p, "file ", 5)) {
            memcpy(name, p + 5, ll - 5);
            name[ll - 5] = '\0';
            if (cvr__study_plain_name(name) && !cvr__study_written(s, name)) fprintf(f, "file %s\n", name);
        }
        p = nl ? nl + 1 : NULL;
    }
    int bad = ferror(f);
    if (fclose(f) || bad || !t) {
        free(t);
        return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    }
    int err = 0;
    if (ftruncate(fd, 0)) err = errno;
    for (size_t off = 0; !err && off < len;) {
        ssize_t w = pwrite(fd, t + off, len - off, (off_t)off);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) err = w < 0 ? errno : EIO;
        else off += (size_t)w;
    }
    if (!err && fsync(fd) && errno != EINVAL) err = errno;
    free(t);
    return err ? folder_error(s->ctx, mpath, "cannot write the study folder's marker", err) : CVR_OK;
}

static cvr_status put_text(cvr_study *s, const char *dir, const char *name, int csv)
{
    char *t = NULL;
    size_t len = 0;
    cvr_status st = make_text(s, csv, &t, &len);
    if (st == CVR_OK) st = cvr__study_put_file(s, dir, name, t, len);
    free(t);
    return st;
}

cvr_status cvr_study_write(cvr_study *s, const char *dir)
{
    if (!s || !dir) return cvr__error(s ? s->ctx : NULL, CVR_ERR_ARG, "cvr_study_write: NULL argument");
    if (!s->have) return cvr__error(s->ctx, CVR_ERR_STATE, "study %s: nothing run yet", s->kind->name);
    if (!*dir) return cvr__error(s->ctx, CVR_ERR_ARG, "study: empty output directory name");
    char mpath[4096], path[4096];
    if (snprintf(mpath, sizeof mpath, "%s/%s", dir, MARKER) >= (int)sizeof mpath ||
        snprintf(path, sizeof path, "%s/study.txt", dir) >= (int)sizeof path)
        return cvr__error(s->ctx, CVR_ERR_ARG, "study: directory name too long");
    int fd;
    char *old;
    cvr_status st = folder_lock(s->ctx, dir, mpath, &fd, &old);
    if (st) return st;
    s->nouts = 0;
    /* F3: not complete from here until study.txt is written again */
    if (unlink(path) && errno != ENOENT) st = folder_error(s->ctx, path, "cannot remove the earlier study.txt", errno);
    if (!st) st = put_text(s, dir, "results.csv", 1);
    if (!st) st = s->kind->plots(s, dir);
    if (!st) { /* the earlier write's files this one did not write */
        for (const char *p = old; *p && !st;) {
            const char *nl = strchr(p, '\n');
            size_t ll = nl ? (size_t)(nl - p) : strlen(p);
            char name[64], stale[4200];
            if (ll > 5 && ll - 5 < sizeof name && !strncmp(p, "file ", 5)) {
                memcpy(name, p + 5, ll - 5);
                name[ll - 5] = '\0';
                if (cvr__study_plain_name(name) && !cvr__study_written(s, name) && strcmp(name, "study.txt")) {
                    snprintf(stale, sizeof stale, "%s/%s", dir, name);
                    if (unlink(stale) && errno != ENOENT)
                        st = folder_error(s->ctx, stale, "cannot remove an earlier study's file", errno);
                }
            }
            p = nl ? nl + 1 : p + ll;
        }
    }
    if (!st) { /* study.txt listed before it is written, then written last */
        if (!cvr__study_written(s, "study.txt") && s->nouts < CVR__STUDY_MAX_OUTS) snprintf(s->outs[s->nouts++], 64, "study.txt");
        st = marker_rewrite(s, fd, mpath, old, 0);
    }
    if (!st) st = put_text(s, dir, "study.txt", 0);
    if (st) {
        char keep[CVR__MSG_MAX];
        snprintf(keep, sizeof keep, "%s", cvr_ctx_errmsg(s->ctx));
        (void)marker_rewrite(s, fd, mpath, old, 1); /* best effort: the next write removes them */
        cvr__error(s->ctx, st, "%s", keep);
    }
    free(old);
    close(fd); /* releases the lock (F2) */
    return st;
}

/* ---- merge (T6) ---- */

#include "core/ctx_internal.h"

/* Read a whole text file (within max_file_bytes). */
static cvr_status slurp(cvr_ctx *ctx, const char *path, char **out)
{
    unsigned char *d = NULL;
    size_t n = 0;
    cvr_status st = cvr__read_file(ctx, path, (size_t)1 << 30, "a study file", &d, &n);
    *out = (char *)d;
    return st;
}

/* One CSV record from *p (T4's quoting) into fields (malloc'd, *nf of them); *p moves past it.
 * Returns 0, 1 at the end of the text, -1 for a malformed record. */
static int csv_record(const char **p, char **fields, size_t max, size_t *nf)
{
    const char *q = *p;
    *nf = 0;
    if (!*q) return 1;
    for (;;) {
        char *f = malloc(strlen(q) + 1);
        size_t len = 0;
        if (!f) return -1;
        if (*q == '"') {
            q++;
            for (;;) {
                if (!*q) {
                    free(f);
                    return -1;
                }
                if (*q == '"') {
                    if (q[1] == '"') {
                        f[len++] = '"';
                        q += 2;
                        continue;
                    }
                    q++;
                    break;
                }
                f[len++] = *q++;
            }
        } else {
            while (*q && *q != ',' && *q != '\n') f[len++] = *q++;
        }
        f[len] = '\0';
        if (*nf >= max) {
            free(f);
            return -1;
        }
        fields[(*nf)++] = f;
        if (*q == ',') {
            q++;
            continue;
        }
        if (*q == '\n') q++;
        else if (*q) return -1;
        break;
    }
    *p = q;
    return 0;
}

typedef struct manifest {
    char kind[64];
    size_t cases;
    int k, n;
    char *defs; /* the "option" lines, joined */
} manifest;

static cvr_status read_manifest(cvr_ctx *ctx, const char *dir, manifest *m)
{
    char path[4096], *text = NULL;
    memset(m, 0, sizeof *m);
    if (snprintf(path, sizeof path, "%s/study.txt", dir) >= (int)sizeof path)
        return cvr__error(ctx, CVR_ERR_ARG, "study merge: directory name too long");
    cvr_status st = slurp(ctx, path, &text);
    if (st) return st;
    size_t cap = strlen(text) + 1;
    m->defs = calloc(cap, 1);
    if (!m->defs) {
        free(text);
        return cvr__error(ctx, CVR_ERR_NOMEM, "study merge: out of memory");
    }
    int have_magic = 0, have_kind = 0, have_cases = 0, have_shard = 0;
    for (char *line = text; line && *line;) {
        char *nl = strchr(line, '\n');
        if (nl) *nl = '\0';
        if (!strcmp(line, "cvr-study 1")) have_magic = 1;
        else if (!strncmp(line, "kind ", 5)) have_kind = snprintf(m->kind, sizeof m->kind, "%s", line + 5) < (int)sizeof m->kind;
        else if (!strncmp(line, "cases ", 6)) {
            char *end;
            m->cases = (size_t)strtoull(line + 6, &end, 10);
            have_cases = !*end;
        } else if (!strncmp(line, "shard ", 6)) have_shard = sscanf(line + 6, "%d/%d", &m->k, &m->n) == 2;
        else if (!strncmp(line, "option ", 7)) {
            strcat(m->defs, line + 7);
            strcat(m->defs, "\n");
        }
        line = nl ? nl + 1 : NULL;
    }
    free(text);
    if (!have_magic || !have_kind || !have_cases || !have_shard || m->n < 1 || m->k < 1 || m->k > m->n) {
        free(m->defs);
        m->defs = NULL;
        return cvr__error(ctx, CVR_ERR_FORMAT, "%s: not a study.txt written by cvr study", path);
    }
    return CVR_OK;
}

/* T7 The merge's output may be none of its shards, nor a folder inside one (a merge over a
 *    shard would destroy it). Compared by device and inode, so links and "./" spellings are
 *    caught: the output (or, when it does not exist yet, its deepest existing ancestor) and every
 *    folder above it, up to the root (where ".." is the folder itself), against each shard. */
static cvr_status merge_output_check(cvr_ctx *ctx, const char *const *dirs, size_t n, const char *outdir)
{
    char p[4096];
    if (snprintf(p, sizeof p, "%s", outdir) >= (int)sizeof p - 4 || !*p)
        return cvr__error(ctx, CVR_ERR_ARG, "study merge: bad output directory name '%s'", outdir);
    struct stat sb;
    while (stat(p, &sb)) { /* not there yet: its parent */
        char *slash = strrchr(p, '/');
        while (slash && slash > p && slash[1] == '\0') { /* "a/b/": drop the trailing slash */
            *slash = '\0';
            slash = strrchr(p, '/');
        }
        if (!slash) {
            snprintf(p, sizeof p, ".");
        } else if (slash == p) {
            p[1] = '\0';
        } else {
            *slash = '\0';
        }
        if (!strcmp(p, ".") && stat(p, &sb)) return CVR_OK; /* no folder to compare */
    }
    for (int depth = 0; depth < 256; depth++) {
        for (size_t i = 0; i < n; i++) {
            struct stat db;
            if (!stat(dirs[i], &db) && db.st_dev == sb.st_dev && db.st_ino == sb.st_ino)
                return cvr__error(ctx, CVR_ERR_ARG,
                                  depth == 0 && !strcmp(p, outdir)
                                      ? "study merge: the output %s is the shard %s: a merge may not write over its "
                                        "input; nothing was written"
                                      : "study merge: the output %s is inside the shard %s: a merge may not write "
                                        "into its input; nothing was written",
                                  outdir, dirs[i]);
        }
        size_t len = strlen(p);
        if (len + 4 >= sizeof p) break;
        memcpy(p + len, "/..", 4);
        struct stat up;
        if (stat(p, &up) || (up.st_dev == sb.st_dev && up.st_ino == sb.st_ino)) break; /* the root */
        sb = up;
    }
    return CVR_OK;
}

cvr_status cvr_study_merge(cvr_ctx *ctx, const char *const *dirs, size_t n, const char *outdir)
{
    if (!dirs || !n || !outdir) return cvr__error(ctx, CVR_ERR_ARG, "study merge: give the shard directories and an output");
    cvr_status st0 = merge_output_check(ctx, dirs, n, outdir);
    if (st0) return st0;
    manifest *ms = calloc(n, sizeof *ms);
    cvr_study *s = NULL;
    char *text = NULL;
    char *fields[512];
    size_t nf = 0;
    cvr_status st = CVR_OK;
    if (!ms) return cvr__error(ctx, CVR_ERR_NOMEM, "study merge: out of memory");
    for (size_t i = 0; i < n && !st; i++) st = read_manifest(ctx, dirs[i], &ms[i]);
    if (st) goto done;
    for (size_t i = 1; i < n; i++) {
        if (strcmp(ms[i].kind, ms[0].kind) || ms[i].cases != ms[0].cases || ms[i].n != ms[0].n ||
            strcmp(ms[i].defs, ms[0].defs)) {
            st = cvr__error(ctx, CVR_ERR_MISMATCH, "study merge: %s and %s are not shards of the same study (%s differ)",
                            dirs[0], dirs[i],
                            strcmp(ms[i].kind, ms[0].kind) ? "kinds" : ms[i].cases != ms[0].cases ? "case counts"
                                                                   : ms[i].n != ms[0].n       ? "shard counts"
                                                                                              : "options");
            goto done;
        }
        for (size_t j = 0; j < i; j++)
            if (ms[j].k == ms[i].k) {
                st = cvr__error(ctx, CVR_ERR_MISMATCH, "study merge: %s and %s are the same shard %d/%d", dirs[j], dirs[i],
                                ms[i].k, ms[i].n);
                goto done;
            }
    }
    if ((size_t)ms[0].n != n) {
        st = cvr__error(ctx, CVR_ERR_MISMATCH, "study merge: the study has %d shards, %zu given", ms[0].n, n);
        goto done;
    }
    /* the study again, from its options */
    st = cvr_study_create(ctx, ms[0].kind, &s);
    if (st) goto done;
    for (char *line = ms[0].defs; *line;) {
        char *nl = strchr(line, '\n'), *eq = strchr(line, '=');
        *nl = '\0';
        if (!eq || eq > nl) {
            st = cvr__error(ctx, CVR_ERR_FORMAT, "%s/study.txt: bad option line '%s'", dirs[0], line);
            goto done;
        }
        *eq = '\0';
        st = cvr_study_set(s, line, eq + 1);
        *eq = '=';
        *nl = '\n';
        if (st) goto done;
        line = nl + 1;
    }
    s->shard_k = s->shard_n = 1;
    s->ran = 1;
    s->ncases = ms[0].cases;
    s->cell = calloc(s->ncases * s->ncols + 1, sizeof *s->cell);
    s->have = calloc(s->ncases + 1, 1);
    if (!s->cell || !s->have) {
        st = cvr__error(ctx, CVR_ERR_NOMEM, "study merge: out of memory");
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/results.csv", dirs[i]);
        free(text);
        text = NULL;
        st = slurp(ctx, path, &text);
        if (st) goto done;
        const char *p = text;
        int r = csv_record(&p, fields, 512, &nf);
        int bad = r != 0 || nf != s->ncols;
        for (size_t k = 0; !bad && k < nf; k++) bad = strcmp(fields[k], s->kind->columns[k]) != 0;
        for (size_t k = 0; k < nf; k++) free(fields[k]);
        nf = 0;
        if (bad) {
            st = cvr__error(ctx, CVR_ERR_MISMATCH, "%s: the header is not that of a %s study", path, s->kind->name);
            goto done;
        }
        for (size_t line = 2;; line++) {
            r = csv_record(&p, fields, 512, &nf);
            if (r == 1) break;
            char *end = NULL;
            size_t c = r == 0 && nf == s->ncols ? (size_t)strtoull(fields[0], &end, 10) : 0;
            if (r != 0 || nf != s->ncols || !end || *end || c >= s->ncases || (int)(c % (size_t)ms[i].n) != ms[i].k - 1 ||
                s->have[c]) {
                st = cvr__error(ctx, r ? CVR_ERR_FORMAT : CVR_ERR_MISMATCH,
                                "%s:%zu: %s", path, line,
                                r || nf != s->ncols ? "malformed row"
                                : !end || *end || c >= s->ncases ? "bad case number"
                                : s->have[c] ? "a case given twice"
                                             : "a case of another shard");
                goto done;
            }
            for (size_t k = 0; k < nf; k++) {
                s->cell[c * s->ncols + k] = fields[k];
                fields[k] = NULL;
            }
            nf = 0;
            s->have[c] = 1;
        }
    }
    for (size_t c = 0; c < s->ncases; c++)
        if (!s->have[c]) {
            st = cvr__error(ctx, CVR_ERR_MISMATCH, "study merge: case %zu is in none of the shards", c);
            goto done;
        }
    {
        /* the merged study's caption */
        size_t need = 32 + strlen(outdir);
        for (size_t i = 0; i < n; i++) need += strlen(dirs[i]) + 1;
        char *cmd = malloc(need);
        if (!cmd) {
            st = cvr__error(ctx, CVR_ERR_NOMEM, "study merge: out of memory");
            goto done;
        }
        strcpy(cmd, "cvr study merge");
        for (size_t i = 0; i < n; i++) {
            strcat(cmd, " ");
            strcat(cmd, dirs[i]);
        }
        strcat(cmd, " -o ");
        strcat(cmd, outdir);
        long ci = cvr__study_key_index(s, "command");
        free(s->val[ci]);
        s->val[ci] = cmd;
    }
    st = cvr_study_write(s, outdir);
done:
    for (size_t k = 0; k < nf; k++) free(fields[k]);
    free(text);
    for (size_t i = 0; i < n; i++) free(ms[i].defs);
    free(ms);
    cvr_study_destroy(s);
    return st;
}
