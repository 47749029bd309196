/* test_layers.c — the library's architecture as a rule (docs/architecture.md "Architecture"): src/ has one
 * folder per stage, and a stage uses only the stages below it — core < image < raster < grid <
 * view < order < methods, oracle (beside each other, neither uses the other) < explore < study. Checked
 * twice: every #include in src/ (internal headers by folder, public headers by the stage that
 * implements them), and every call between the built objects (nm on $CVR_BUILD/obj/src). Within
 * a stage the calls between files form no cycle. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "support/testutil.h"

typedef struct stage {
    const char *name;
    int rank;
} stage;
static const stage stages[] = {
    {"core", 0}, {"image", 1}, {"raster", 2}, {"grid", 3}, {"view", 4},
    {"order", 5}, {"methods", 6}, {"oracle", 6}, {"explore", 7}, {"study", 8},
};
#define NSTAGES (int)(sizeof stages / sizeof stages[0])

/* The stage that implements each public header. */
static const char *const public_home[][2] = {
    {"status.h", "core"},     {"version.h", "core"},      {"limits.h", "core"},      {"image.h", "image"},         {"metrics.h", "image"},
    {"raster.h", "raster"},   {"raster_script.h", "raster"}, {"grid.h", "grid"},        {"plot3d.h", "grid"},
    {"synthetic.h", "grid"},  {"vtk.h", "grid"},          {"view.h", "view"},         {"transfer.h", "view"},       {"order.h", "order"},
    {"method.h", "methods"},  {"multipass.h", "methods"}, {"arrangement.h", "methods"}, {"tet_projection.h", "methods"},
    {"raycast.h", "oracle"},  {"band.h", "explore"},      {"multiblock.h", "grid"},      {"restrict.h", "explore"},
    {"study.h", "study"},
};

static int stage_of(const char *name, size_t len)
{
    for (int i = 0; i < NSTAGES; i++)
        if (strlen(stages[i].name) == len && !strncmp(stages[i].name, name, len)) return i;
    return -1;
}

/* May stage a use stage b? Itself, or any stage of a lower rank. */
static int may_use(int a, int b) { return a == b || stages[b].rank < stages[a].rank; }

static void test_rule_itself(void **state)
{
    (void)state;
    int core = stage_of("core", 4), methods = stage_of("methods", 7), oracle = stage_of("oracle", 6),
        raster = stage_of("raster", 6), explore = stage_of("explore", 7);
    assert_true(may_use(methods, raster));
    assert_true(may_use(raster, core));
    assert_true(may_use(explore, oracle));
    assert_false(may_use(raster, methods)); /* upwards */
    assert_false(may_use(methods, oracle)); /* beside */
    assert_false(may_use(oracle, methods));
    assert_int_equal(stage_of("nowhere", 7), -1);
}

/* The stage a quoted include names, from the including file's stage: "X/..." is stage X,
 * "cvr/NAME.h" the stage of public_home, a bare name the includer's own folder. -1: unknown. */
static int include_stage(const char *inc, int self)
{
    const char *slash = strchr(inc, '/');
    if (!slash) return self;
    if (!strncmp(inc, "cvr/", 4)) {
        for (size_t i = 0; i < sizeof public_home / sizeof public_home[0]; i++)
            if (!strcmp(inc + 4, public_home[i][0])) return stage_of(public_home[i][1], strlen(public_home[i][1]));
        return -1;
    }
    return stage_of(inc, (size_t)(slash - inc));
}

static void test_includes_point_down(void **state)
{
    (void)state;
    static char list[1 << 16];
    assert_int_equal(tu_run("ls src/*/*.c src/*/*.h", list, sizeof list), 0);
    int files = 0, bad = 0, seen_stage[16] = {0};
    for (char *path = strtok(list, "\n"); path; path = strtok(NULL, "\n")) {
        const char *d = path + 4, *e = strchr(d, '/');
        assert_non_null(e);
        int self = stage_of(d, (size_t)(e - d));
        if (self < 0) fprintf(stderr, "%s: folder is not a stage\n", path);
        assert_true(self >= 0);
        seen_stage[self] = 1;
        size_t len;
        unsigned char *txt = tu_read_file(path, &len);
        assert_non_null(txt);
        txt[len] = '\0';
        for (char *p = (char *)txt; (p = strstr(p, "#include \"")) != NULL;) {
            p += 10;
            char *q = strchr(p, '"');
            assert_non_null(q);
            char inc[256];
            size_t n = (size_t)(q - p) < sizeof inc - 1 ? (size_t)(q - p) : sizeof inc - 1;
            memcpy(inc, p, n);
            inc[n] = '\0';
            int to = include_stage(inc, self);
            if (to < 0 || !may_use(self, to)) {
                fprintf(stderr, "%s includes \"%s\" (%s)\n", path, inc, to < 0 ? "unknown stage" : stages[to].name);
                bad++;
            }
            p = q;
        }
        free(txt);
        files++;
    }
    for (int i = 0; i < NSTAGES; i++) assert_true(seen_stage[i]);
    assert_true(files > 40);
    assert_int_equal(bad, 0);
    /* the classifier can fail */
    assert_false(may_use(stage_of("raster", 6), include_stage("methods/method_internal.h", stage_of("raster", 6))));
    assert_false(may_use(stage_of("image", 5), include_stage("cvr/raster.h", stage_of("image", 5))));
    assert_int_equal(include_stage("cvr/no_such.h", 0), -1);
}

/* ---- calls between objects ---- */

#define MAXOBJ 128
#define MAXSYM 4096
typedef struct graph {
    int nobj;
    char obj[MAXOBJ][96]; /* "stage/file" */
    int nsym;
    char sym[MAXSYM][128];
    int def[MAXSYM];      /* the object defining sym */
    unsigned char edge[MAXOBJ][MAXOBJ];
} graph;

static int obj_index(graph *g, const char *name)
{
    for (int i = 0; i < g->nobj; i++)
        if (!strcmp(g->obj[i], name)) return i;
    assert_true(g->nobj < MAXOBJ);
    snprintf(g->obj[g->nobj], sizeof g->obj[0], "%s", name);
    return g->nobj++;
}

static int obj_stage(const graph *g, int o)
{
    const char *s = strchr(g->obj[o], '/');
    return stage_of(g->obj[o], s ? (size_t)(s - g->obj[o]) : strlen(g->obj[o]));
}

/* nm over every object; pass 0 records definitions, pass 1 the references between objects. */
static void build_graph(graph *g, const char *objdir)
{
    static char out[1 << 22];
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "cd '%s' && for o in */*.o; do echo \"@ $o\"; nm $o; done", objdir);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    for (int pass = 0; pass < 2; pass++) {
        char *copy = strdup(out);
        assert_non_null(copy);
        int cur = -1;
        char *save = NULL;
        for (char *line = strtok_r(copy, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
            if (line[0] == '@') {
                char name[96];
                snprintf(name, sizeof name, "%s", line + 2);
                char *dot = strrchr(name, '.');
                if (dot) *dot = '\0';
                cur = obj_index(g, name);
                continue;
            }
            char a[64], b[64], c[128];
            int k = sscanf(line, "%63s %63s %127s", a, b, c);
            if (pass == 0 && k == 3 && strchr("TDRB", b[0]) && !strncmp(c, "cvr", 3)) {
                assert_true(g->nsym < MAXSYM);
                snprintf(g->sym[g->nsym], sizeof g->sym[0], "%s", c);
                g->def[g->nsym++] = cur;
            } else if (pass == 1 && k == 2 && a[0] == 'U' && !strncmp(b, "cvr", 3)) {
                for (int s = 0; s < g->nsym; s++)
                    if (!strcmp(g->sym[s], b) && g->def[s] != cur) g->edge[cur][g->def[s]] = 1;
            }
        }
        free(copy);
    }
}

/* 1 when a path of calls leads from object a back to a (within its stage). */
static int on_cycle(const graph *g, int start, int at, unsigned char *seen)
{
    for (int b = 0; b < g->nobj; b++) {
        if (!g->edge[at][b] || obj_stage(g, b) != obj_stage(g, start)) continue;
        if (b == start) return 1;
        if (seen[b]) continue;
        seen[b] = 1;
        if (on_cycle(g, start, b, seen)) return 1;
    }
    return 0;
}

static int check_graph(const graph *g, int verbose)
{
    int bad = 0;
    for (int a = 0; a < g->nobj; a++)
        for (int b = 0; b < g->nobj; b++)
            if (g->edge[a][b] && !may_use(obj_stage(g, a), obj_stage(g, b))) {
                if (verbose) fprintf(stderr, "%s calls %s: upwards or sideways\n", g->obj[a], g->obj[b]);
                bad++;
            }
    for (int a = 0; a < g->nobj; a++) {
        unsigned char seen[MAXOBJ] = {0};
        if (on_cycle(g, a, a, seen)) {
            if (verbose) fprintf(stderr, "%s is on a cycle of calls within its stage\n", g->obj[a]);
            bad++;
        }
    }
    return bad;
}

static void test_calls_point_down(void **state)
{
    (void)state;
    char objdir[1024];
    snprintf(objdir, sizeof objdir, "%s/obj/src", getenv("CVR_BUILD") && *getenv("CVR_BUILD") ? getenv("CVR_BUILD") : "build");
    /* only the objects of sources that still exist (a build folder may keep stale ones) */
    char list[1 << 16];
    assert_int_equal(tu_run("cd src && ls */*.c", list, sizeof list), 0);
    graph *g = calloc(1, sizeof *g);
    assert_non_null(g);
    build_graph(g, objdir);
    int present = 0;
    for (int o = 0; o < g->nobj; o++) {
        char want[128];
        snprintf(want, sizeof want, "%s.c\n", g->obj[o]);
        if (!strstr(list, want)) { /* stale: drop its edges */
            for (int b = 0; b < g->nobj; b++) g->edge[o][b] = g->edge[b][o] = 0;
            continue;
        }
        assert_true(obj_stage(g, o) >= 0);
        present++;
    }
    assert_true(present >= 30);
    int edges = 0;
    for (int a = 0; a < g->nobj; a++)
        for (int b = 0; b < g->nobj; b++) edges += g->edge[a][b];
    printf("%d objects, %d calling pairs\n", present, edges);
    assert_true(edges > 50);
    assert_int_equal(check_graph(g, 1), 0);
    /* the check can fail: a call upwards, and a loop of two files in one stage */
    int ra = obj_index(g, "raster/raster"), me = obj_index(g, "methods/renderer");
    g->edge[ra][me] = 1;
    assert_int_equal(check_graph(g, 0), 1);
    g->edge[ra][me] = 0;
    int a = -1, b = -1; /* a call within one stage, then the call back */
    for (int x = 0; x < g->nobj && a < 0; x++)
        for (int y = 0; y < g->nobj; y++)
            if (g->edge[x][y] && x != y && obj_stage(g, x) == obj_stage(g, y)) { a = x; b = y; break; }
    assert_true(a >= 0);
    g->edge[b][a] = 1;
    assert_true(check_graph(g, 0) >= 2);
    free(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rule_itself),
        cmocka_unit_test(test_includes_point_down),
        cmocka_unit_test(test_calls_point_down),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
