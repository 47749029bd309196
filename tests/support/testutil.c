/* testutil.c — helpers shared by the cmocka tests (see testutil.h). */
#include "testutil.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

char *mkdtemp(char *template);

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

const char *tu_tmpdir(void)
{
    static char dir[64];
    if (!dir[0]) {
        strcpy(dir, "/tmp/cvrtest.XXXXXX");
        if (!mkdtemp(dir)) { strcpy(dir, "/tmp"); }
    }
    return dir;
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
