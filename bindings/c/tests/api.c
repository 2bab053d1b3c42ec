/* The C library's API as a caller sees it, for tests/it/embed.rs: argv[1] is the project's
 * root. Exits 0 when every check holds, else prints the failed one and exits 1. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mdlc.h"

#define CHECK(cond)                                                               \
    do {                                                                          \
        if (!(cond)) {                                                            \
            fprintf(stderr, "%s:%d: failed: %s (%s)\n", __FILE__, __LINE__, #cond, \
                    mdlc_last_error());                                           \
            return 1;                                                             \
        }                                                                         \
    } while (0)

static const char BAD[] = "<behavior type=\"slot\"><slot delta=\"400\"><move id=\"8\" angle=\"-400\"/></slot></behavior>";

int main(int argc, char **argv) {
    CHECK(argc == 2);
    char kick[4096];
    snprintf(kick, sizeof kick, "%s/examples/nao/kick.xml", argv[1]);

    /* check: the diagnostics of `mdlc check --format json`. */
    MdlcDiagnostics *d = NULL;
    CHECK(mdlc_check((const uint8_t *)BAD, strlen(BAD), "bad.xml", NULL, &d) == MDLC_STATUS_OK);
    CHECK(mdlc_diagnostics_len(d) == 1);
    MdlcDiagnostic one;
    CHECK(mdlc_diagnostic(d, 0, &one) == MDLC_STATUS_OK);
    CHECK(strcmp(one.code, "mdl::check::joint_limit") == 0 && strcmp(one.severity, "error") == 0);
    CHECK(strcmp(one.file, "bad.xml") == 0 && one.line == 1 && one.column > 1 && one.help != NULL);
    CHECK(mdlc_diagnostic(d, 1, &one) == MDLC_STATUS_USAGE);
    mdlc_diagnostics_free(d);

    /* compile: errors come with their diagnostics. */
    MdlcBehavior *b = NULL;
    d = NULL;
    CHECK(mdlc_compile((const uint8_t *)BAD, strlen(BAD), NULL, NULL, NULL, 0, &b, &d) == MDLC_STATUS_DIAGNOSTICS);
    CHECK(b == NULL && mdlc_diagnostics_len(d) == 1 && strstr(mdlc_last_error(), "joint_limit") != NULL);
    mdlc_diagnostics_free(d);
    CHECK(mdlc_compile_file("no-such-file.xml", NULL, NULL, 0, &b, NULL) == MDLC_STATUS_IO);
    CHECK(mdlc_compile_file(kick, "no-such-robot", NULL, 0, &b, NULL) == MDLC_STATUS_ROBOT);
    MdlcParam typo = {"kick_kq", 1.0};
    CHECK(mdlc_compile_file(kick, NULL, &typo, 1, &b, NULL) == MDLC_STATUS_USAGE);
    MdlcParam kp = {"kick_kp", 9.0};
    CHECK(mdlc_compile_file(kick, "nao", &kp, 1, &b, NULL) == MDLC_STATUS_OK);
    CHECK(mdlc_behavior_joints(b) == 22 && strcmp(mdlc_behavior_joint_name(b, 8), "LKnee") == 0);
    CHECK(strcmp(mdlc_behavior_perceptor(b, 0), "hj1") == 0 && strcmp(mdlc_behavior_effector(b, 0), "he1") == 0);
    CHECK(mdlc_behavior_joint_name(b, 22) == NULL && mdlc_behavior_sensors(b) > 0);

    /* bytes round trip; a .mdlb for another robot is refused. */
    uint8_t *bytes = NULL;
    size_t len = 0;
    CHECK(mdlc_behavior_to_bytes(b, false, &bytes, &len) == MDLC_STATUS_OK && len > 8 && memcmp(bytes, "MDLB", 4) == 0);
    MdlcBehavior *again = NULL;
    CHECK(mdlc_load(bytes, len, NULL, &again) == MDLC_STATUS_OK && mdlc_behavior_joints(again) == 22);
    CHECK(mdlc_load(bytes, len, "t1", &again) == MDLC_STATUS_BYTECODE);
    CHECK(mdlc_load((const uint8_t *)"MDLB junk", 9, NULL, &again) == MDLC_STATUS_BYTECODE);
    mdlc_bytes_free(bytes, len);

    /* An engine runs the kick to its end, and again after a restart. */
    MdlcEngine *e = NULL;
    CHECK(mdlc_engine_new(NULL, NULL, NULL, NULL, &e) == MDLC_STATUS_NULL);
    CHECK(mdlc_engine_new(b, NULL, NULL, NULL, &e) == MDLC_STATUS_OK);
    double angles[22] = {0}, targets[22], commands[22];
    unsigned char active[22];
    CHECK(mdlc_engine_tick(e, 0.0, angles, 3, NULL, 0, targets, commands, active) == MDLC_STATUS_USAGE);
    CHECK(mdlc_engine_tick(e, 0.0, NULL, 22, NULL, 0, NULL, NULL, NULL) == MDLC_STATUS_NULL);
    for (int pass = 0; pass < 2; pass++) {
        int ticks = 0;
        while (!mdlc_engine_done(e) && ticks < 1000) {
            CHECK(mdlc_engine_tick(e, ticks * 0.02, angles, 22, NULL, 0, targets, commands, active) == MDLC_STATUS_OK);
            for (int j = 0; j < 22; j++)
                if (active[j]) angles[j] += commands[j] * 0.02;
            ticks++;
        }
        CHECK(mdlc_engine_done(e) && ticks > 50 && ticks < 1000);
        mdlc_engine_restart(e);
        CHECK(!mdlc_engine_done(e));
        memset(angles, 0, sizeof angles);
    }
    mdlc_engine_free(e);
    mdlc_behavior_free(again);
    mdlc_behavior_free(b);
    mdlc_behavior_free(NULL);
    printf("ok\n");
    return 0;
}
