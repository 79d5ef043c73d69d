/* The classic CAN wire model: the order of arbitration, and how many bits a frame occupies from
 * SOF to the end of EOF, stuff bits included. Their one implementation, included by the C modules that use them
 * (bench/bus/_wire.c for the Python API and whole columns, bench/bus/server/_line.c for every
 * frame a line starts).
 *
 * The frame's bits from SOF to the end of the data field, MSB first: SOF (0), then standard:
 * 11-bit ID, RTR, IDE (0), r0 (0), DLC; extended: 11-bit base ID, SRR (1), IDE (1), 18-bit
 * extension, RTR, r1 (0), r0 (0), DLC; then the data bytes (none for a remote frame). CRC-15
 * (polynomial 0x4599, initial value 0) over them follows; stuffing covers SOF to the end of the
 * CRC: after five equal bits the transmitter inserts their complement, which starts a new run.
 * The CRC delimiter, ACK slot and delimiter and the 7-bit EOF (10 bits) are never stuffed. */

#ifndef BENCH_WIRE_BITS_H
#define BENCH_WIRE_BITS_H

#include <stdint.h>

/* Recessive bits after EOF before the next SOF may start (not counted in frame_bit_count). */
#define INTERMISSION_BITS 3

/* An integer that orders frames as bitwise arbitration does: the lowest key wins. The
 * arbitration field is laid out MSB-first in 32 bits: base ID, then RTR and IDE=0 for a
 * standard frame, or SRR=1, IDE=1, the 18 extension bits and RTR for an extended one. So a
 * standard frame beats an extended frame with the same base ID, and a data frame beats a remote
 * frame with the same ID. */
static inline long long arbitration_key(long long can_id, int extended, int remote)
{
    if (extended)
        return ((can_id >> 18) << 21) | (3LL << 19) | ((can_id & 0x3FFFF) << 1) | remote;
    return (can_id << 21) | ((long long)remote << 20);
}

#define TAIL_BITS 10
#define CRC_POLY 0x4599
#define MAX_BITS (39 + 64 + 15)

static inline int frame_bit_count(uint32_t can_id, int extended, int remote, int dlc,
                                  const uint8_t *data)
{
    uint8_t bits[MAX_BITS];
    int n = 0;
    bits[n++] = 0; /* SOF */
    if (extended) {
        for (int k = 28; k >= 18; k--) bits[n++] = (can_id >> k) & 1;
        bits[n++] = 1; /* SRR */
        bits[n++] = 1; /* IDE */
        for (int k = 17; k >= 0; k--) bits[n++] = (can_id >> k) & 1;
        bits[n++] = remote ? 1 : 0;
        bits[n++] = 0; /* r1 */
        bits[n++] = 0; /* r0 */
    } else {
        for (int k = 10; k >= 0; k--) bits[n++] = (can_id >> k) & 1;
        bits[n++] = remote ? 1 : 0;
        bits[n++] = 0; /* IDE */
        bits[n++] = 0; /* r0 */
    }
    for (int k = 3; k >= 0; k--) bits[n++] = (dlc >> k) & 1;
    if (!remote) {
        for (int i = 0; i < dlc && i < 8; i++)
            for (int k = 7; k >= 0; k--) bits[n++] = (data[i] >> k) & 1;
    }
    unsigned crc = 0;
    for (int i = 0; i < n; i++) {
        unsigned feedback = bits[i] ^ ((crc >> 14) & 1);
        crc = ((crc << 1) & 0x7FFF) ^ (feedback ? CRC_POLY : 0);
    }
    for (int k = 14; k >= 0; k--) bits[n++] = (crc >> k) & 1;
    int last = 1, run = 1, stuffed = 0; /* the idle bus is recessive: SOF starts a fresh run */
    for (int i = 0; i < n; i++) {
        if (bits[i] == last) {
            run++;
        } else {
            last = bits[i];
            run = 1;
        }
        if (run == 5) { /* the complement goes in, and starts a run of its own value */
            stuffed++;
            last = 1 - last;
            run = 1;
        }
    }
    return n + stuffed + TAIL_BITS;
}

#endif
