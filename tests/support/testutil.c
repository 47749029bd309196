/* testutil.c — helpers shared by the cmocka tests (see testutil.h). */
#include "testutil.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <dirent.h>


const char *tu_data_dir(void)
{
    const char *d = getenv("CVR_DATA");
    return (d && *d) ? d : "../shared/data";
}

const char *tu_data_path(int slot, const char *name)
{
    static char buf[4][4096];
    slot &= 3;
    snprintf(buf[slot], sizeof buf[slot], "%s/%s", tu_data_dir(), name);
    return buf[slot];
}

int tu_file_exists(const char *path) { return access(path, R_OK) == 0; }

int tu_thin(void)
{
    const char *t = getenv("CVR_TEST_THIN");
    long n = (t && *t) ? strtol(t, NULL, 10) : 1;
    return n < 1 ? 1 : (n > 1000 ? 1000 : (int)n);
}

int tu_thin_runs(void)
{
    const char *t = getenv("CVR_TEST_THIN_RUNS");
    if (!t || !*t) return tu_thin();
    long n = strtol(t, NULL, 10);
    return n < 1 ? 1 : (n > 1000 ? 1000 : (int)n);
}

const char *tu_cli(void)
{
    static char buf[4096];
    const char *b = getenv("CVR_BUILD");
    snprintf(buf, sizeof buf, "%s/cvr", (b && *b) ? b : "build");
    return buf;
}

int tu_run(const char *cmd, char *out, size_t outsz)
{
    char full[8192];
    snprintf(full, sizeof full, "%s 2>&1", cmd);
    FILE *p = popen(full, "r");
    if (!p) return -1;
    size_t n = 0;
    char tmp[4096];
    size_t got;
    while ((got = fread(tmp, 1, sizeof tmp, p)) > 0) {
        if (out && outsz > 1 && n < outsz - 1) {
            size_t take = got < outsz - 1 - n ? got : outsz - 1 - n;
            memcpy(out + n, tmp, take);
            n += take;
        }
    }
    if (out && outsz) out[n] = '\0';
    int st = pclose(p);
    if (st == -1) return -1;
    if (WIFEXITED(st)) return WEXITSTATUS(st);
    if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
    return -1;
}

int tu_cli_run(const char *args, char *out, size_t outsz)
{
    char cwd[1024], cmd[4096];
    if (!getcwd(cwd, sizeof cwd)) return -1;
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s%s%s' %s 2>&1", tu_tmpdir(), tu_cli()[0] == '/' ? "" : cwd,
             tu_cli()[0] == '/' ? "" : "/", tu_cli(), args);
    return tu_run(cmd, out, outsz);
}

/* T2: the directory lives under $TMPDIR (default /tmp) and is removed with everything in it when
 * the process that made it exits (atexit: after the last test, also when tests failed — cmocka
 * turns a failed assertion or a caught signal into a failed test and returns from main). A child
 * of fork() leaves it alone (the pid check), and a process killed outright (a sanitizer's report
 * ends in _exit) is covered by tools/run_tests.sh, which gives each test binary a TMPDIR of its
 * own and removes it after. */
static char tmp_dir[4096];
static pid_t tmp_owner;

/* Remove path and, for a directory, everything under it (links are removed, never followed). */
static void remove_tree(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0) return;
    if (S_ISDIR(st.st_mode)) {
        DIR *d = opendir(path);
        if (d) {
            struct dirent *e;
            while ((e = readdir(d)) != NULL) {
                if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
                char sub[4096];
                int n = snprintf(sub, sizeof sub, "%s/%s", path, e->d_name);
                if (n > 0 && (size_t)n < sizeof sub) remove_tree(sub);
            }
            closedir(d);
        }
        rmdir(path);
    } else {
        unlink(path);
    }
}

static void remove_tmpdir(void)
{
    if (tmp_dir[0] && getpid() == tmp_owner) remove_tree(tmp_dir);
}

const char *tu_tmpdir(void)
{
    if (!tmp_dir[0]) {
        const char *base = getenv("TMPDIR");
        if (!base || !*base) base = "/tmp";
        int n = snprintf(tmp_dir, sizeof tmp_dir, "%s/cvrtest.XXXXXX", base);
        if (n < 0 || (size_t)n >= sizeof tmp_dir || !mkdtemp(tmp_dir)) {
            /* nowhere to write: tests that need files fail on their first open, and say where */
            snprintf(tmp_dir, sizeof tmp_dir, "%s/cvrtest-unwritable", base);
            return tmp_dir;
        }
        tmp_owner = getpid();
        atexit(remove_tmpdir);
    }
    return tmp_dir;
}

unsigned char *tu_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    if (fseek(f, 0, SEEK_END) != 0) { fclose(f); return NULL; }
    long sz = ftell(f);
    if (sz < 0) { fclose(f); return NULL; }
    rewind(f);
    unsigned char *buf = malloc((size_t)sz + 1);
    if (!buf) { fclose(f); return NULL; }
    if (fread(buf, 1, (size_t)sz, f) != (size_t)sz) { free(buf); fclose(f); return NULL; }
    fclose(f);
    buf[sz] = 0; /* also a C string, for the tests that read a text file whole */
    if (len) *len = (size_t)sz;
    return buf;
}

int tu_write_file(const char *path, const void *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    size_t w = fwrite(data, 1, len, f);
    int rc = fclose(f);
    return (w == len && rc == 0) ? 0 : -1;
}
