/* Runs a behavior with the C library on given inputs, for tests/it/embed.rs: argv[1] is the
 * behavior; each line of standard input is one tick, "time angle0 angle1 ..."; each line of
 * standard output the tick's "active0 ... target0 ... command0 ..." (doubles in %.17g, which
 * reads back exactly). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mdlc.h"

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: replay BEHAVIOR < inputs\n");
        return 2;
    }
    MdlcBehavior *behavior = NULL;
    MdlcDiagnostics *diagnostics = NULL;
    if (mdlc_compile_file(argv[1], NULL, NULL, 0, &behavior, &diagnostics) != MDLC_STATUS_OK) {
        fprintf(stderr, "%s: %s\n", argv[1], mdlc_last_error());
        mdlc_diagnostics_free(diagnostics);
        return 1;
    }
    MdlcEngine *engine = NULL;
    if (mdlc_engine_new(behavior, NULL, NULL, NULL, &engine) != MDLC_STATUS_OK) {
        fprintf(stderr, "%s\n", mdlc_last_error());
        return 1;
    }
    size_t n = mdlc_behavior_joints(behavior);
    double *angles = calloc(n, sizeof *angles), *targets = calloc(n, sizeof *targets), *commands = calloc(n, sizeof *commands);
    unsigned char *active = calloc(n, 1);
    double time;
    while (scanf("%lf", &time) == 1) {
        for (size_t j = 0; j < n; j++) {
            if (scanf("%lf", &angles[j]) != 1) {
                fprintf(stderr, "a tick needs %zu angles\n", n);
                return 2;
            }
        }
        if (mdlc_engine_tick(engine, time, angles, n, NULL, 0, targets, commands, active) != MDLC_STATUS_OK) {
            fprintf(stderr, "%s\n", mdlc_last_error());
            return 1;
        }
        for (size_t j = 0; j < n; j++) printf("%d ", active[j]);
        for (size_t j = 0; j < n; j++) printf("%.17g ", targets[j]);
        for (size_t j = 0; j < n; j++) printf("%.17g%s", commands[j], j + 1 < n ? " " : "\n");
    }
    mdlc_engine_free(engine);
    mdlc_behavior_free(behavior);
    free(angles);
    free(targets);
    free(commands);
    free(active);
    return 0;
}
