/* What a C board and the process that hosts it give each other (docs/c-firmware.md, "Several
 * C boards in one process").
 *
 * A board is a shared object: its firmware with the bench's runtime linked in, every symbol
 * hidden but hil_board_entry, so that each board loaded into a process has its own globals,
 * model and background loop. The host (c_board/host/host.c) owns what a process has once: the
 * one connection to the kernel (every packet a BUNDLE, each board on a channel of it), the
 * signal handlers, the watchdog thread, and the loop that hands each board the packets the
 * kernel sent it. A board calls the host only through HilHost, and the host the board only
 * through HilBoardOps. */
#ifndef HIL_BOARD_ENTRY_H
#define HIL_BOARD_ENTRY_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#define HIL_ENTRY_VERSION 1

typedef struct {
    /* queue ``packet`` for the kernel on the board's channel (sent at the host's next flush) */
    void (*send)(int channel, const uint8_t *packet, size_t n);
    /* the next packet the kernel sent the board, valid until the next call for the channel;
     * NULL when none has come and ``block`` is 0. *n == 0: the kernel dropped the board */
    const uint8_t *(*next)(int channel, size_t *n, int block);
    const char *socket; /* the kernel's, for messages */
} HilHost;

typedef struct {
    int version; /* HIL_ENTRY_VERSION */
    /* parse the board's options, greet the kernel, open its lines, run main() from reset to
     * its first EINT, and queue its first YIELD */
    void (*start)(const HilHost *host, int channel, int argc, char **argv);
    /* handle what the kernel sent: 1 once the run ended for it (its report written) */
    int (*step)(void);
    const char *(*name)(void);
    int (*in_firmware)(void); /* its main() is running: a signal is its */
    void (*probe)(int sig, siginfo_t *info, void *context); /* the idle probe's timer signal */
    void (*crashed)(int sig);  /* a fatal signal while it ran: its line, then _exit */
    void (*check_hung)(void);  /* the watchdog's look: an ISR or DINT too long ends it */
} HilBoardOps;

const HilBoardOps *hil_board_entry(void);

#endif
