/* test_cli_render_options.c — every option of `cvr render` either acts or is refused (issue 27,
 * rule O3 of tools/cvr/cmd_render.c): each option named in `cvr help render` is run against every
 * method x blend x framebuffer on a small grid; where this file's table (written from the manual,
 * not from cmd_render.c's) says it applies, the run must exit 0 and change the image or the
 * printed output; elsewhere it must exit 2 naming the option. An option in the help text that is
 * missing from the table fails the test, so a new option cannot slip through. Also: one lost count
 * (rule L2): --stats' lost and --lost-map's total are the same with --framebuffer u8, f32 and
 * both, and the image asked for is byte-identical with and without them. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: runs the CLI */

static char out[65536];

static int run(const char *args)
{
    static char cmd[16384];
    snprintf(cmd, sizeof cmd, "%s render %s", tu_cli(), args);
    return tu_run(cmd, out, sizeof out);
}

static const char *tmp(const char *name)
{
    static char buf[8][1024];
    static int slot;
    slot = (slot + 1) & 7;
    snprintf(buf[slot], sizeof buf[slot], "%s/%s", tu_tmpdir(), name);
    return buf[slot];
}

enum { DL = 1, FD = 2, SP = 4, IN = 8, TE = 16, RC = 32, PROJ = 31, DEPTH = 30, ALL = 63 };
enum { LIN = 1, MP = 2, EX = 4, ANYB = 7 };
enum { U8 = 1, F32 = 2, BOTH = 4, ANYF = 7, HAS8 = U8 | BOTH };
static const char *const methods[] = {"depthless", "faces-depth", "splat", "incoherent", "tetra", "raycast"};
static const char *const blends[] = {"linear", "multipass", "exact"};
static const char *const fbs[] = {"", "u8", "f32", "both"}; /* "" = not given */

/* What each option does, from docs and `cvr help render`. kind: 'a' must act (change the output)
 * where it applies; 'n' acts without changing this grid's output (named why); 'x' not run here
 * (named why and where it is tested). */
typedef struct row {
    const char *name, *arg, *pre; /* option, its argument(s) as run, options both runs need */
    unsigned m, b, f;             /* where it applies: methods, blends, effective framebuffer */
    char kind;
    const char *why;
} row;

#define EYE "--eye -0.9,-0.4,0.9 --look-at 0.5,0.5,0.5 --perspective 60"
static row rows[] = {
    {"azimuth", "--azimuth 50", "", ALL, ANYB, ANYF, 'a', NULL},
    {"elevation", "--elevation 40", "", ALL, ANYB, ANYF, 'a', NULL},
    {"roll", "--roll 30", "", ALL, ANYB, ANYF, 'a', NULL},
    {"zoom", "--zoom 1.5", "", ALL, ANYB, ANYF, 'a', NULL},
    {"perspective", "--perspective 40", "", ALL, ANYB, ANYF, 'a', NULL},
    {"size", "--size 20x24", "", ALL, ANYB, ANYF, 'a', NULL},
    {"eye", "--eye -0.8,-0.5,1.0", EYE, ALL, ANYB, ANYF, 'a', NULL},
    {"look-at", "--look-at 0.5,0.6,0.4", EYE, ALL, ANYB, ANYF, 'a', NULL},
    {"up", "--up 0,1,0", EYE, ALL, ANYB, ANYF, 'a', NULL},
    {"tf", "--tf @TF", "", ALL, ANYB, ANYF, 'a', NULL},
    {"unit-distance", "--unit-distance 0.05", "", DEPTH | RC, ANYB, ANYF, 'a', NULL},
    {"intensity", "--intensity 0.5", "", ALL, ANYB, ANYF, 'a', NULL},
    {"opacity", "--opacity 0.3", "", ALL, ANYB, ANYF, 'a', NULL},
    {"background", "--background 0.2,0.1,0,1", "", ALL, ANYB, ANYF, 'a', NULL},
    {"variant", "--variant opacity", "", DL, ANYB, ANYF, 'a', NULL},
    {"splat-overlap", "--splat-overlap 0.5", "", SP, ANYB, ANYF, 'a', NULL},
    {"supersample", "--supersample 2", "", RC, ANYB, ANYF, 'a', NULL},
    {"multipass-fit", "--multipass-fit paper", "", DEPTH, MP, ANYF, 'a', NULL},
    {"vertex-colour", "--vertex-colour integral", "", DEPTH, ANYB, ANYF, 'a', NULL},
    {"dither", "--dither on", "", PROJ, ANYB, HAS8, 'a', NULL},
    {"product", "--product trunc", "", DEPTH, ANYB, HAS8, 'a', NULL}, /* depthless: ONE,ONE is exact */
    {"stats", "--stats", "", PROJ, ANYB, ANYF, 'a', NULL},
    {"timings", "--timings", "", ALL, ANYB, ANYF, 'a', NULL},
    {"compare", "--compare @TRUTH", "", ALL, ANYB, ANYF, 'a', NULL},
    {"heatmap", "--heatmap @HEAT", "--compare @TRUTH", ALL, ANYB, ANYF, 'a', NULL},
    {"lost-map", "--lost-map @LOST", "", PROJ, ANYB, ANYF, 'a', NULL}, /* multipass f32: below */
    {"float-out", "--float-out @FLOAT", "", PROJ, ANYB, F32 | BOTH, 'a', NULL},
    {"box", "--box 0,0,0,0.5,1,1", "", PROJ, ANYB, ANYF, 'a', NULL},
    {"list-cells", "--list-cells 3", "--box 0,0,0,0.5,1,1", PROJ, ANYB, ANYF, 'a', NULL},
    {"origins", "--origins", "", PROJ, ANYB, ANYF, 'a', NULL},
    {"band", "--band 0.5,0.2", "", PROJ, ANYB, ANYF, 'a', NULL},
    {"band-cycle", "--band-cycle 2", "--band 0.5,0.2", PROJ, ANYB, ANYF, 'a', NULL},
    {"order", "--order centroid", "", PROJ, ANYB, ANYF, 'n', "any correct order gives this grid's image"},
    {"threads", "--threads 2", "", ALL, ANYB, ANYF, 'n', "output identical for any thread count"},
    {"max-pixels", "--max-pixels 100", "", 0, 0, 0, 'a', NULL}, /* 24x20 > 100: refused everywhere */
    {"max-points", "--max-points 10", "", 0, 0, 0, 'a', NULL},
    {"method", NULL, NULL, 0, 0, 0, 'x', "a dimension of this test"},
    {"blend", NULL, NULL, 0, 0, 0, 'x', "a dimension of this test; refused with raycast (test_raycast_refuses)"},
    {"framebuffer", NULL, NULL, 0, 0, 0, 'x', "a dimension of this test; refused with raycast"},
    {"grid", NULL, NULL, 0, 0, 0, 'x', "every run's grid"},
    {"output", NULL, NULL, 0, 0, 0, 'x', "every run's output"},
    {"xyz", NULL, NULL, 0, 0, 0, 'x', "PLOT3D input: test_cli_render.c, test_plot3d.c"},
    {"q", NULL, NULL, 0, 0, 0, 'x', "PLOT3D input"},
    {"function", NULL, NULL, 0, 0, 0, 'x', "PLOT3D input"},
    {"grid-file", NULL, NULL, 0, 0, 0, 'x', "VTK input: test_vtk.c"},
    {"array", NULL, NULL, 0, 0, 0, 'x', "VTK input"},
    {"preset", NULL, NULL, 0, 0, 0, 'x', "ParaView presets: test_cli_tf.c"},
    {"max-file-bytes", NULL, NULL, 0, 0, 0, 'x', "a limit on input files: test_limits.c"},
    {"max-primitives", NULL, NULL, 0, 0, 0, 'x', "a limit: test_limits.c"},
    {"max-view-bytes", NULL, NULL, 0, 0, 0, 'x', "a limit: test_limits.c"},
};

static const row *find_row(const char *name)
{
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++)
        if (!strcmp(rows[i].name, name)) return &rows[i];
    return NULL;
}

/* Every --option named in `cvr help render` has a row. */
static void test_help_covered(void **state)
{
    (void)state;
    static char help[65536], cmd[2048];
    snprintf(cmd, sizeof cmd, "%s help render", tu_cli());
    assert_int_equal(tu_run(cmd, help, sizeof help), 0);
    int n = 0;
    for (const char *p = help; (p = strstr(p, "--")) != NULL;) {
        p += 2;
        char name[64];
        size_t k = 0;
        while (k + 1 < sizeof name && ((*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') || *p == '-')) name[k++] = *p++;
        name[k] = 0;
        if (k < 2) continue;
        if (!find_row(name)) fail_msg("--%s is in `cvr help render` but not in this test's table", name);
        n++;
    }
    assert_true(n > 40);
}

static void subst(char *dst, size_t n, const char *src)
{
    static const char *const keys[] = {"@TRUTH", "@HEAT", "@LOST", "@FLOAT", "@TF"};
    static const char *const files[] = {"truth.exr", "heat.png", "lost.png", "float.exr", "tf.txt"};
    size_t used = 0;
    dst[0] = 0;
    while (*src && used + 1 < n) {
        int hit = 0;
        for (int k = 0; k < 5 && !hit; k++)
            if (!strncmp(src, keys[k], strlen(keys[k]))) {
                int w = snprintf(dst + used, n - used, "%s", tmp(files[k]));
                used += w > 0 ? (size_t)w : 0;
                src += strlen(keys[k]);
                hit = 1;
            }
        if (!hit) dst[used++] = *src++;
        dst[used] = 0;
    }
}

static int same_file(const char *a, const char *b)
{
    size_t na = 0, nb = 0;
    unsigned char *pa = tu_read_file(a, &na), *pb = tu_read_file(b, &nb);
    int same = pa && pb && na == nb && memcmp(pa, pb, na) == 0;
    free(pa);
    free(pb);
    return same;
}

static void test_every_option(void **state)
{
    (void)state;
    static char cmd[4096], base_out[65536], args[4096], pre[1024], arg[1024];
    const char *grid = "--grid warped:4x5x3 --size 24x20 --threads 1";
    snprintf(args, sizeof args, "%s --method raycast -o %s", grid, tmp("truth.exr"));
    if (run(args) != 0) fail_msg("truth: %s", out);
    const char *tf = "# cvr transfer function\nspace normalized\n0 0 0 1 0\n1 1 0.5 0 0.8\n";
    assert_int_equal(tu_write_file(tmp("tf.txt"), tf, strlen(tf)), 0);
    int checked = 0, refused = 0, acted = 0, last_rc = 0;
    static char last_pre[1024];
    for (int m = 0; m < 6; m++)
        for (int b = 0; b < 3; b++)
            for (int f = 0; f < 4; f++) {
                if (m == 5 && (b > 0 || f > 0)) continue; /* the oracle: no blend, no framebuffer */
                /* T1b: one blend x framebuffer pair in tu_thin_runs() for each method (make tsan: 8,
                 * make sanitize: 3; the runs use one thread), and the oracle always. The pair j =
                 * 4b + f with j = -7m (mod stride): with stride 3 every framebuffer and blend of
                 * every method comes up, with 8 each method keeps one framebuffer, a different one
                 * for each (j % stride alone would keep the same framebuffer everywhere). */
                const int stride = tu_thin_runs();
                if (stride > 1 && m < 5 && (4 * b + f + 7 * m) % stride != 0) continue;
                /* the effective framebuffer: .png gets u8 unless exact; f32 is written as .exr */
                int eff = f == 1 ? U8 : f == 2 ? F32 : f == 3 ? BOTH : (b == 2 ? F32 : U8);
                const char *ext = eff == F32 || m == 5 ? "exr" : "png";
                char dims[256];
                snprintf(dims, sizeof dims, "--method %s%s%s%s%s", methods[m], m == 5 ? "" : " --blend ",
                         m == 5 ? "" : blends[b], f ? " --framebuffer " : "", fbs[f]);
                for (size_t r = 0; r < sizeof rows / sizeof rows[0]; r++) {
                    const row *ro = &rows[r];
                    if (ro->kind == 'x') continue;
                    subst(pre, sizeof pre, ro->pre);
                    subst(arg, sizeof arg, ro->arg);
                    char ob[64], ot[64];
                    snprintf(ob, sizeof ob, "base.%s", ext);
                    snprintf(ot, sizeof ot, "test.%s", ext);
                    char saved[1100];
                    snprintf(saved, sizeof saved, "%s", tmp(ot));
                    if (r == 0 || strcmp(pre, last_pre) != 0) { /* the base run, once per companions */
                        snprintf(args, sizeof args, "%s %s %s -o %s", grid, dims, pre, tmp(ob));
                        last_rc = run(args);
                        snprintf(last_pre, sizeof last_pre, "%s", pre);
                        memcpy(base_out, out, sizeof out);
                        rename(tmp(ob), saved);
                    }
                    if (last_rc != 0) continue; /* this combination (with its companions) is refused itself */
                    /* the same output name, so that printed paths agree */
                    snprintf(cmd, sizeof cmd, "%s %s %s %s -o %s", grid, dims, pre, arg, tmp(ob));
                    const char *outp = tmp(ob);
                    int rt = run(cmd);
                    unsigned mb = 1u << m, bb = 1u << b;
                    int applies = (ro->m & mb) && (m == 5 || (ro->b & bb)) && (m == 5 || (ro->f & (unsigned)eff));
                    if (!strcmp(ro->name, "lost-map") && m != 5 && b == 1 && eff == F32) applies = 0; /* L2 */
                    if (!strcmp(ro->name, "float-out") && m != 5 && f == 0) applies = 1; /* implies both */
                    checked++;
                    if (!applies) {
                        char want[80];
                        snprintf(want, sizeof want, "--%s", ro->name);
                        if (!strncmp(ro->name, "max-", 4)) snprintf(want, sizeof want, "limit"); /* the library's message */
                        if (!strcmp(ro->name, "vertex-colour") && m == 0) snprintf(want, sizeof want, "vertex colour"); /* the renderer's */
                        if (rt != 2 || !strstr(out, want))
                            fail_msg("%s with %s: expected exit 2 naming %s, got %d: %s", arg, dims, want, rt, out);
                        refused++;
                        continue;
                    }
                    if (rt != 0) fail_msg("%s with %s: expected it to act, got exit %d: %s", arg, dims, rt, out);
                    if (ro->kind == 'n') continue;
                    if (same_file(outp, saved) && !strcmp(out, base_out))
                        fail_msg("%s with %s: exit 0 and the same image and output: silently ignored", arg, dims);
                    acted++;
                }
            }
    print_message("options: %d runs checked, %d refused, %d acted\n", checked, refused, acted);
    assert_true(refused > 100 / (2 * tu_thin_runs()) && acted > 500 / (2 * tu_thin_runs()));
}

/* The oracle refuses what it has no use for (the examples), by name. */
static void test_raycast_refuses(void **state)
{
    (void)state;
    static const char *const bad[] = {"--framebuffer u8", "--blend exact", "--blend linear", "--order centroid",
                                      "--stats", "--multipass-fit paper"};
    char args[1024];
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        snprintf(args, sizeof args, "--grid box:3x3x3 --size 16x16 --method raycast %s -o %s", bad[i], tmp("r.exr"));
        assert_int_equal(run(args), 2);
        char name[64];
        sscanf(bad[i], "%63s", name);
        if (!strstr(out, name)) fail_msg("%s: %s", bad[i], out);
    }
    snprintf(args, sizeof args, "--grid box:5x5x5 --size 16x16 --method incoherent --supersample 4 -o %s", tmp("s.png"));
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "--supersample applies to --method raycast only"));
    snprintf(args, sizeof args, "--grid box:5x5x5 --size 16x16 --method incoherent --multipass-fit paper -o %s", tmp("s.png"));
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "--multipass-fit needs --blend multipass"));
}

static unsigned long long stat_lost(const char *o)
{
    const char *p = strstr(o, " lost ");
    if (!p) fail_msg("no lost counter in: %s", o);
    return strtoull(p + 6, NULL, 10);
}

static unsigned long long map_total(const char *o)
{
    const char *p = strstr(o, "lost-fragment map: ");
    if (!p) fail_msg("no lost map line in: %s", o);
    return strtoull(p + 19, NULL, 10);
}

/* L2: one lost count. Each method's lost counter and lost map agree across u8, f32 and both, and
 * the image asked for is the same bytes with and without --stats --lost-map. */
static void test_lost_count_agrees(void **state)
{
    (void)state;
    const char *grid = "--grid warped:9x9x9 --size 64x64 --opacity 0.3";
    char args[2048];
    for (int m = 0; m < 5; m++)
        for (int b = 0; b < 3; b++) {
            if (m == 0 && b) continue;
            unsigned long long lost[3] = {0, 0, 0}, total[3] = {0, 0, 0};
            int have[3] = {0, 0, 0};
            for (int f = 0; f < 3; f++) {
                if (f == 0 && b == 2) continue;        /* exact needs a float buffer */
                if (f == 1 && b == 1) continue;        /* multipass f32 alone: n/a (below) */
                const char *ext = f == 1 ? "exr" : "png";
                char o1[64], o2[64];
                snprintf(o1, sizeof o1, "lc1.%s", ext);
                snprintf(o2, sizeof o2, "lc2.%s", ext);
                snprintf(args, sizeof args, "%s --method %s --blend %s --framebuffer %s --stats --lost-map %s -o %s", grid,
                         methods[m], blends[b], fbs[f + 1], tmp("lcmap.png"), tmp(o1));
                if (run(args) != 0) fail_msg("%s: %s", args, out);
                lost[f] = stat_lost(out);
                total[f] = map_total(out);
                have[f] = 1;
                snprintf(args, sizeof args, "%s --method %s --blend %s --framebuffer %s -o %s", grid, methods[m],
                         blends[b], fbs[f + 1], tmp(o2));
                if (run(args) != 0) fail_msg("%s: %s", args, out);
                if (!same_file(tmp(o1), tmp(o2)))
                    fail_msg("%s %s %s: the image changed with --stats --lost-map", methods[m], blends[b], fbs[f + 1]);
                assert_int_equal(lost[f], total[f]);
            }
            for (int f = 0; f < 3; f++)
                for (int g = 0; g < 3; g++)
                    if (have[f] && have[g] && lost[f] != lost[g])
                        fail_msg("%s %s: lost %llu with %s, %llu with %s", methods[m], blends[b], lost[f], fbs[f + 1],
                                 lost[g], fbs[g + 1]);
        }
    /* multipass into f32 alone: an 8-bit buffer would change the primitives (B7): said, not counted */
    snprintf(args, sizeof args, "%s --method incoherent --blend multipass --framebuffer f32 --stats -o %s", grid, tmp("n.exr"));
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "lost n/a"));
}

/* The case: the NASA combustor, u8 against both (skipped without the data). */
static void test_lost_count_nasa(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(0, "combxyz.bin"), *q = tu_data_path(1, "combq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) skip();
    char args[2048];
    unsigned long long l[2];
    for (int f = 0; f < 2; f++) {
        snprintf(args, sizeof args, "--xyz %s --q %s --method incoherent --size 128x128 --framebuffer %s --stats -o %s", xyz,
                 q, f ? "both" : "u8", tmp("comb.png"));
        if (run(args) != 0) fail_msg("%s", out);
        l[f] = stat_lost(out);
    }
    assert_true(l[0] > 1000);
    assert_int_equal(l[0], l[1]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_help_covered),
        cmocka_unit_test(test_raycast_refuses),
        cmocka_unit_test(test_every_option),
        cmocka_unit_test(test_lost_count_agrees),
        cmocka_unit_test(test_lost_count_nasa),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
