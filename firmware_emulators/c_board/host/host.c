/* The process that hosts C boards: one or several, each a shared object (board_entry.h).
 *
 *     hil-c-host --socket PATH --board BOARD.so BOARD-OPTIONS... [--board BOARD.so ...]
 *
 * It holds what a process has once: the connection to the kernel, on which every packet is a
 * BUNDLE and each board has a channel (bench/bus/protocol.py), so that what the kernel has for
 * the process's boards at an instant is one packet and one wake, and what they answer leaves
 * as one; the signal handlers (the idle probe's timer signal and the fatal ones go to the
 * board that runs); and the watchdog thread. Each board keeps its own globals: a second board
 * of the same shared object is loaded from a copy of it. A board's end by error ends the
 * process (its boards share a fate, docs/c-firmware.md); exit 2 for a mistake in the command. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/sendfile.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "board_entry.h"

#define MAX_BOARDS 64
#define BUNDLE 'B'
#define ENTRY 6                          /* channel (u16), length (u32) */
#define MAX_ONE (1 + 8 + 4096 * 24)      /* the longest plain packet (protocol.py) */
#define MAX_PACKET (1 + ENTRY + MAX_ONE) /* a BUNDLE holds at least one of them */
#define RECEIVE_BYTES (4 * MAX_PACKET)

typedef struct Packet {
    struct Packet *next;
    size_t n;
    uint8_t data[];
} Packet;

typedef struct {
    const HilBoardOps *ops;
    int argc;
    char **argv;
    Packet *head, *tail, *taken; /* what came for it; the packet it holds */
    int done;
} Hosted;

static Hosted boards[MAX_BOARDS];
static int n_boards, realtime;
static volatile int active = -1; /* the board the thread runs, for signals */
static const char *socket_path;
static int sock = -1;
static uint8_t out[MAX_PACKET] = {BUNDLE};
static size_t out_len = 1;
static uint8_t *in;

static void __attribute__((noreturn, format(printf, 2, 3))) fail(int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("hil-c-host: error: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    _exit(code);
}

/* --- the connection --- */

static void flush(void)
{
    if (out_len == 1) return;
    while (send(sock, out, out_len, 0) < 0)
        if (errno != EINTR) fail(2, "the kernel at %s went away (%s)", socket_path, strerror(errno));
    out_len = 1;
}

static void queue(int channel, const uint8_t *packet, size_t n)
{
    if (out_len + ENTRY + n > MAX_PACKET) flush();
    uint16_t c = (uint16_t)channel;
    uint32_t length = (uint32_t)n;
    memcpy(out + out_len, &c, 2);
    memcpy(out + out_len + 2, &length, 4);
    memcpy(out + out_len + ENTRY, packet, n);
    out_len += ENTRY + n;
}

/* one packet from the kernel, its entries queued for their boards */
static void read_packet(void)
{
    ssize_t n;
    while ((n = recv(sock, in, RECEIVE_BYTES, 0)) < 0)
        if (errno != EINTR) fail(2, "lost the kernel at %s (%s)", socket_path, strerror(errno));
    if (n == 0) fail(2, "the kernel at %s closed the connection", socket_path);
    if (in[0] != BUNDLE) fail(2, "a packet 0x%02X from the kernel on a shared connection", in[0]);
    for (size_t at = 1; at < (size_t)n;) {
        uint16_t channel;
        uint32_t length;
        if ((size_t)n - at < ENTRY) fail(2, "a truncated BUNDLE entry from the kernel");
        memcpy(&channel, in + at, 2);
        memcpy(&length, in + at + 2, 4);
        at += ENTRY;
        if (length > (size_t)n - at || channel >= n_boards)
            fail(2, "a malformed BUNDLE entry from the kernel");
        Packet *p = malloc(sizeof *p + length);
        if (!p) fail(2, "out of memory");
        p->next = NULL;
        p->n = length;
        memcpy(p->data, in + at, length);
        at += length;
        if (length >= 2 && p->data[0] == 'W') realtime = p->data[1]; /* (its WELCOME) */
        Hosted *b = &boards[channel];
        if (b->tail) b->tail->next = p;
        else b->head = p;
        b->tail = p;
    }
}

static void host_send(int channel, const uint8_t *packet, size_t n) { queue(channel, packet, n); }

static const uint8_t *host_next(int channel, size_t *n, int block)
{
    Hosted *b = &boards[channel];
    free(b->taken);
    b->taken = NULL;
    while (!b->head) {
        if (!block) return NULL;
        flush(); /* (what it waits for was asked) */
        read_packet();
    }
    b->taken = b->head;
    b->head = b->head->next;
    if (!b->head) b->tail = NULL;
    *n = b->taken->n;
    return b->taken->data;
}

static HilHost host = {.send = host_send, .next = host_next};

/* --- signals and the watchdog --- */

static void on_probe(int sig, siginfo_t *info, void *context)
{
    int a = active;
    if (a >= 0 && boards[a].ops->in_firmware()) boards[a].ops->probe(sig, info, context);
}

static void on_crash(int sig)
{
    int a = active;
    if (a >= 0) boards[a].ops->crashed(sig); /* (it exits) */
    char text[128];
    int n = snprintf(text, sizeof text, "hil-c-host: crashed with %s outside its boards\n",
                     sigabbrev_np(sig) ? sigabbrev_np(sig) : "?");
    if (write(2, text, (size_t)n) < 0) _exit(3);
    _exit(3);
}

#if defined(__SANITIZE_ADDRESS__)
/* a sanitized build (hil-bench up --sanitize): AddressSanitizer reports its own crashes, with
 * the stack; leak checking needs ptrace, which a container may not allow */
const char *__asan_default_options(void) { return "detect_leaks=0"; }
#define CRASH_SIGNALS {SIGILL, SIGABRT}
#else
#define CRASH_SIGNALS {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}
#endif

static void install_signals(void)
{
    struct sigaction probe = {.sa_sigaction = on_probe, .sa_flags = SA_RESTART | SA_SIGINFO};
    sigemptyset(&probe.sa_mask);
    struct sigaction crash = {.sa_handler = on_crash, .sa_flags = SA_RESETHAND};
    int fatal[] = CRASH_SIGNALS;
    if (sigaction(SIGUSR1, &probe, NULL)) fail(2, "cannot install its signal handlers");
    for (size_t i = 0; i < sizeof fatal / sizeof fatal[0]; i++) sigaction(fatal[i], &crash, NULL);
}

static void *watchdog(void *arg)
{
    (void)arg;
    for (;;) {
        usleep(50000);
        for (int i = 0; i < n_boards; i++)
            if (!boards[i].done) boards[i].ops->check_hung();
    }
    return NULL;
}

/* --- loading the boards --- */

/* a board's shared object, loaded so that its globals are its own: a second board of the same
 * file gets a copy (dlopen would hand back the first one's) */
static const HilBoardOps *load(const char *path, int index)
{
    static struct stat seen[MAX_BOARDS];
    struct stat st;
    if (stat(path, &st)) fail(2, "no board %s (%s)", path, strerror(errno));
    char copy[4096];
    const char *from = path;
    for (int i = 0; i < index; i++) {
        if (seen[i].st_dev != st.st_dev || seen[i].st_ino != st.st_ino) continue;
        const char *tmp = getenv("TMPDIR");
        snprintf(copy, sizeof copy, "%s/hil-board-%d-%d.so", tmp && *tmp ? tmp : "/tmp",
                 (int)getpid(), index);
        int src = open(path, O_RDONLY), dst = open(copy, O_WRONLY | O_CREAT | O_TRUNC, 0700);
        if (src < 0 || dst < 0 || sendfile(dst, src, NULL, (size_t)st.st_size) != st.st_size)
            fail(2, "cannot copy %s to %s (%s)", path, copy, strerror(errno));
        close(src);
        close(dst);
        from = copy;
        break;
    }
    seen[index] = st;
    void *handle = dlopen(from, RTLD_NOW | RTLD_LOCAL);
    if (from != path) unlink(copy); /* (loaded: the mapping stays) */
    if (!handle) fail(2, "cannot load the board %s: %s", path, dlerror());
    const HilBoardOps *(*entry)(void) = (const HilBoardOps *(*)(void))dlsym(handle,
                                                                          "hil_board_entry");
    if (!entry) fail(2, "%s is not a hil-bench C board (no hil_board_entry)", path);
    const HilBoardOps *ops = entry();
    if (!ops || ops->version != HIL_ENTRY_VERSION)
        fail(2, "%s was built for another version of hil-bench: build it again", path);
    return ops;
}

static void parse(int argc, char **argv)
{
    int i = 1;
    if (argc < 3 || strcmp(argv[1], "--socket")) goto usage;
    socket_path = argv[2];
    for (i = 3; i < argc;) {
        if (strcmp(argv[i], "--board") || i + 1 >= argc) goto usage;
        if (n_boards == MAX_BOARDS) fail(2, "more than %d boards in one process", MAX_BOARDS);
        Hosted *b = &boards[n_boards];
        b->argv = argv + i + 1; /* (its argv[0] is its shared object) */
        for (i += 2; i < argc && strcmp(argv[i], "--board"); i++) {}
        b->argc = (int)(argv + i - b->argv);
        n_boards++;
    }
    if (n_boards) return;
usage:
    fail(2, "usage: hil-c-host --socket PATH --board BOARD.so [OPTIONS...] [--board ...]");
}

static void connect_kernel(void)
{
    struct sockaddr_un addr = {.sun_family = AF_UNIX};
    if (strlen(socket_path) >= sizeof addr.sun_path) fail(2, "socket path too long");
    strcpy(addr.sun_path, socket_path);
    sock = socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
    if (sock < 0 || connect(sock, (struct sockaddr *)&addr, sizeof addr) < 0)
        fail(2, "no hil-bench kernel at %s (%s)", socket_path, strerror(errno));
    int buffer = 4 * 1024 * 1024;
    setsockopt(sock, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
}

int main(int argc, char **argv)
{
    parse(argc, argv);
    in = malloc(RECEIVE_BYTES);
    if (!in) fail(2, "out of memory");
    for (int i = 0; i < n_boards; i++) boards[i].ops = load(boards[i].argv[0], i);
    install_signals();
    connect_kernel();
    host.socket = socket_path;
    pthread_t dog;
    if (pthread_create(&dog, NULL, watchdog, NULL)) fail(2, "cannot start its watchdog");
    for (int i = 0; i < n_boards; i++) { /* each joins as it is set up, in the order given */
        active = i;
        boards[i].ops->start(&host, i, boards[i].argc, boards[i].argv);
    }
    active = -1;
    for (int running = n_boards; running;) {
        int ready = 0;
        for (int i = 0; i < n_boards; i++) ready |= !boards[i].done && boards[i].head;
        if (!ready) {
            flush();
            read_packet();
        }
        for (int i = 0; i < n_boards; i++) {
            Hosted *b = &boards[i];
            if (b->done || !b->head) continue;
            active = i;
            if (b->ops->step()) {
                b->done = 1;
                running--;
            }
            active = -1;
            if (realtime) flush(); /* (the bus waits for nobody: its frames go now) */
        }
    }
    flush();
    return 0;
}
