/* A complete, minimal SimSpark agent for the NAO in C that runs an mdlc behavior with the mdlc C
 * library: its own socket code and perception parsing, mdlc's engine for the motion. The same
 * agent as examples/python/agent.py: it creates a NAO, beams it behind the ball, runs stand.xml
 * then kick_simspark.xml for their whole duration, and prints what it measured itself (the ball's
 * distance seen by its camera after the kick, and whether the accelerometer says it stands).
 *
 *   cargo build --release -p mdlc-c
 *   cc -O2 -Ibindings/c/include examples/c/agent.c -Ltarget/release -lmdlc_c \
 *      -Wl,-rpath,"$PWD/target/release" -lm -o agent
 *   mdlc serve simspark      # prints: simspark (pid N, ...): agents 127.0.0.1:A, monitors 127.0.0.1:M
 *   ./agent 127.0.0.1:A 127.0.0.1:M [BEHAVIOR [PREP]]
 *
 * Protocol facts used (docs/servers.md): frames are a 4-byte big-endian length and
 * S-expressions; `(HJ (n hj1) (ax 17.19))` gives an angle in degrees; `(he1 <rad/s>)` commands a
 * joint; in sync mode every cycle ends with `(syn)`; the ball is `(B (pol <m> ...))` in `See`. */
#include <arpa/inet.h>
#include <math.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "mdlc.h"

#define MAX_FRAME (1 << 20)

static int connect_to(const char *address) {
    char host[256];
    const char *colon = strrchr(address, ':');
    if (!colon || (size_t)(colon - address) >= sizeof host) return -1;
    memcpy(host, address, (size_t)(colon - address));
    host[colon - address] = '\0';
    struct sockaddr_in to = {.sin_family = AF_INET, .sin_port = htons((uint16_t)atoi(colon + 1))};
    if (inet_pton(AF_INET, host, &to.sin_addr) != 1) return -1;
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    if (fd < 0 || connect(fd, (struct sockaddr *)&to, sizeof to) != 0) return -1;
    return fd;
}

static int send_frame(int fd, const char *text) {
    size_t len = strlen(text);
    if (len == 0) return -1; /* never an empty frame */
    uint32_t be = htonl((uint32_t)len);
    if (write(fd, &be, 4) != 4) return -1;
    for (size_t sent = 0; sent < len;) {
        ssize_t k = write(fd, text + sent, len - sent);
        if (k <= 0) return -1;
        sent += (size_t)k;
    }
    return 0;
}

static int read_exactly(int fd, char *buf, size_t n) {
    for (size_t got = 0; got < n;) {
        ssize_t k = read(fd, buf + got, n - got);
        if (k <= 0) return -1;
        got += (size_t)k;
    }
    return 0;
}

/* One frame into `buf` (NUL-terminated); its length, or -1. */
static long receive_frame(int fd, char *buf) {
    uint32_t be;
    if (read_exactly(fd, (char *)&be, 4) != 0) return -1;
    uint32_t len = ntohl(be);
    if (len >= MAX_FRAME || read_exactly(fd, buf, len) != 0) return -1;
    buf[len] = '\0';
    return (long)len;
}

/* The number after `(tag (n name) (ax ` in a perception, or NAN. */
static double joint_angle(const char *frame, const char *perceptor) {
    char key[64];
    snprintf(key, sizeof key, "(HJ (n %s) (ax ", perceptor);
    const char *at = strstr(frame, key);
    return at ? strtod(at + strlen(key), NULL) : NAN;
}

static int three(const char *frame, const char *key, double v[3]) {
    const char *at = strstr(frame, key);
    return at && sscanf(at + strlen(key), "%lf %lf %lf", &v[0], &v[1], &v[2]) == 3;
}

/* The engine's sensors by name (gyro.x, acc.z, frp.lf, ...) from SimSpark's own values. */
static void read_sensors(const MdlcBehavior *b, const char *frame, double *sensors) {
    double gyro[3], acc[3];
    int has_gyro = three(frame, "(GYR (n torso) (rt ", gyro), has_acc = three(frame, "(ACC (n torso) (a ", acc);
    for (size_t i = 0; i < mdlc_behavior_sensors(b); i++) {
        const char *name = mdlc_behavior_sensor_name(b, i);
        const char *part = strchr(name, '.');
        int axis = part ? (int)(strchr("xyz", part[1]) ? strchr("xyz", part[1]) - "xyz" : 0) : 0;
        if (strncmp(name, "gyro.", 5) == 0 && has_gyro) sensors[i] = gyro[axis];
        if (strncmp(name, "acc.", 4) == 0 && has_acc) sensors[i] = acc[axis];
        if (strncmp(name, "frp.", 4) == 0) {
            char key[32];
            double f[3];
            snprintf(key, sizeof key, "(FRP (n %s) (c ", part + 1);
            const char *at = strstr(frame, key);
            /* FRP is sent only while in contact: absent is 0 N. */
            sensors[i] = at && three(strstr(at, "(f "), "(f ", f) ? f[2] : 0.0;
        }
    }
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: agent AGENT_HOST:PORT MONITOR_HOST:PORT [BEHAVIOR [PREP]]\n");
        return 2;
    }
    const char *path = argc > 3 ? argv[3] : "examples/nao/kick_simspark.xml";
    const char *prep_path = argc > 4 ? argv[4] : "examples/nao/stand.xml";
    MdlcBehavior *main_behavior = NULL, *prep = NULL;
    MdlcEngine *engine = NULL;
    if (mdlc_compile_file(path, "nao", NULL, 0, &main_behavior, NULL) != MDLC_STATUS_OK ||
        mdlc_compile_file(prep_path, "nao", NULL, 0, &prep, NULL) != MDLC_STATUS_OK ||
        mdlc_engine_new(main_behavior, prep, NULL, NULL, &engine) != MDLC_STATUS_OK) {
        fprintf(stderr, "agent: %s\n", mdlc_last_error());
        return 1;
    }
    size_t n = mdlc_behavior_joints(main_behavior), ns = mdlc_behavior_sensors(main_behavior);
    double *angles = calloc(n, sizeof *angles), *commands = calloc(n, sizeof *commands), *sensors = calloc(ns, sizeof *sensors);
    unsigned char *active = calloc(n, 1);
    char *frame = malloc(MAX_FRAME), *out = malloc(64 * n + 16);

    int agent = connect_to(argv[1]);
    if (agent < 0 || send_frame(agent, "(scene rsg/agent/nao/nao_hetero.rsg 0)") != 0 || receive_frame(agent, frame) < 0 ||
        send_frame(agent, "(init (unum 1)(teamname mdlcC))") != 0) {
        fprintf(stderr, "agent: cannot join the server at %s\n", argv[1]);
        return 1;
    }
    long cycles = 0;
    double ball = NAN, acc[3] = {NAN, NAN, NAN}, ended_at = NAN, now = 0.0;
    for (;;) {
        if (receive_frame(agent, frame) < 0) {
            fprintf(stderr, "agent: the server closed the connection\n");
            return 1;
        }
        cycles++;
        const char *t = strstr(frame, "(time (now ");
        if (t) now = strtod(t + 11, NULL);
        const char *b = strstr(frame, "(B (pol ");
        if (b && cycles > 10) ball = strtod(b + 8, NULL);
        three(frame, "(ACC (n torso) (a ", acc);
        /* The first cycles: placed behind the ball and settled, then the game is started. */
        if (cycles <= 25) {
            send_frame(agent, cycles == 2 || cycles == 3 ? "(beam -0.17 0.055 0)(syn)" : "(syn)");
            if (cycles == 25) {
                int monitor = connect_to(argv[2]);
                if (monitor < 0 || send_frame(monitor, "(playMode PlayOn)") != 0) {
                    fprintf(stderr, "agent: cannot reach the monitor port %s\n", argv[2]);
                    return 1;
                }
                close(monitor);
            }
            continue;
        }
        for (size_t j = 0; j < n; j++) {
            double a = joint_angle(frame, mdlc_behavior_perceptor(main_behavior, j));
            if (!isnan(a)) angles[j] = a;
        }
        read_sensors(main_behavior, frame, sensors);
        if (mdlc_engine_tick(engine, now, angles, n, sensors, ns, NULL, commands, active) != MDLC_STATUS_OK) {
            fprintf(stderr, "agent: %s\n", mdlc_last_error());
            return 1;
        }
        /* Every hinge: the PID's command where the behavior commands the joint, else 0 (hold);
         * degrees/s to rad/s. */
        size_t used = 0;
        for (size_t j = 0; j < n; j++) {
            double w = active[j] ? commands[j] * M_PI / 180.0 : 0.0;
            used += (size_t)snprintf(out + used, 64, "(%s %.4f)", mdlc_behavior_effector(main_behavior, j), w);
        }
        snprintf(out + used, 16, "(syn)");
        send_frame(agent, out);
        if (mdlc_engine_done(engine) && isnan(ended_at)) ended_at = now;
        if (!isnan(ended_at) && now - ended_at >= 4.0) break;
    }
    close(agent);
    printf("ran %s after %s: %ld cycles\n", path, prep_path, cycles);
    printf("ball seen %.2f m away 4 s after the behavior ended\n", ball);
    printf("robot %s (accelerometer z %.2f m/s²)\n", acc[2] > 7.0 ? "upright" : "fallen", acc[2]);
    mdlc_engine_free(engine);
    mdlc_behavior_free(main_behavior);
    mdlc_behavior_free(prep);
    free(angles), free(commands), free(sensors), free(active), free(frame), free(out);
    return isnan(ball) ? 1 : 0;
}
