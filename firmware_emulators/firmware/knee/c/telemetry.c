/* The KNEE main controller's telemetry on its serial GUI link: one frame every 10 ms, the
 * format of firmware_emulators/firmware/knee/telemetry.py (the host's decoder):
 *
 * - the payload, little-endian, 35 bytes: version, a 16-bit sequence number (+1 per frame,
 *   wrapping), the controller's time in ms, then the variables in fixed point, each rounded
 *   half to even and saturated to its field;
 * - a CRC-16/CCITT-FALSE (0x1021, initial 0xFFFF) over the payload, appended big-endian;
 * - COBS framing and one 0x00 delimiter.
 *
 * Frames wait in a 128-byte software buffer behind SCI-A's 16-byte FIFO; a frame that does not
 * fit is dropped and the next one that gets through says so (TELEMETRY_FLAG_TX_DROPPED). */
#include <math.h>
#include <string.h>

#include "knee.h"

#define VERSION 1
#define PAYLOAD_BYTES 35
#define TX_BUFFER 128U
#define FIFO_DEPTH 16U

static uint8_t tx[TX_BUFFER];
static uint16_t tx_n;

/* round(value / scale), saturated to low..high, little-endian into ``out`` */
static uint8_t *field(uint8_t *out, double value, double scale, double low, double high,
                      int bytes)
{
    double raw = nearbyint(value / scale);
    raw = raw < low ? low : raw > high ? high : raw;
    int64_t word = (int64_t)raw;
    for (int i = 0; i < bytes; i++) *out++ = (uint8_t)(word >> (8 * i));
    return out;
}

#define U8(out, v, s) field(out, v, s, 0, 0xFF, 1)
#define U16(out, v, s) field(out, v, s, 0, 0xFFFF, 2)
#define S16(out, v, s) field(out, v, s, -0x8000, 0x7FFF, 2)

static uint16_t crc16(const uint8_t *data, int n)
{
    uint16_t crc = 0xFFFF;
    for (int i = 0; i < n; i++) {
        crc ^= (uint16_t)(data[i] << 8);
        for (int bit = 0; bit < 8; bit++)
            crc = (uint16_t)(crc & 0x8000U ? (crc << 1) ^ 0x1021U : crc << 1);
    }
    return crc;
}

/* COBS of n < 254 bytes into out (n + 1 bytes) */
static int cobs(const uint8_t *in, int n, uint8_t *out)
{
    int code_at = 0, w = 1;
    uint8_t code = 1;
    for (int i = 0; i < n; i++) {
        if (in[i]) {
            out[w++] = in[i];
            code++;
        } else {
            out[code_at] = code;
            code_at = w++;
            code = 1;
        }
    }
    out[code_at] = code;
    return w;
}

void telemetry_queue(KneeState *s, uint32_t time_ms)
{
    uint8_t payload[PAYLOAD_BYTES + 2], *p = payload;
    p = U8(p, VERSION, 1);
    p = U16(p, s->seq, 1);
    p = field(p, time_ms, 1, 0, 0xFFFFFFFF, 4);
    for (int k = 0; k < 3; k++) p = S16(p, s->angles[k], 0.01);
    p = U8(p, s->stance, 1);
    p = U16(p, s->plantar, 0.001);
    p = U16(p, s->profile.stroke_mm, 0.01);
    p = U16(p, s->reference, 0.01);
    p = U16(p, s->eha_lvdt, 0.01);
    p = S16(p, s->eha_rpm, 1);
    p = U16(p, s->eha_bar, 0.1);
    for (int k = 0; k < FIRINGS; k++) p = U16(p, s->profile.strength[k], 1e-4);
    p = U8(p, s->flags | (knee_eha_lost(s) ? TELEMETRY_FLAG_EHA_LOST : 0U), 1);
    uint16_t crc = crc16(payload, PAYLOAD_BYTES);
    payload[PAYLOAD_BYTES] = (uint8_t)(crc >> 8);
    payload[PAYLOAD_BYTES + 1] = (uint8_t)crc;
    s->seq++;
    uint8_t frame[PAYLOAD_BYTES + 4];
    int n = cobs(payload, PAYLOAD_BYTES + 2, frame);
    frame[n++] = 0;
    if (tx_n + n > TX_BUFFER) {
        s->flags = TELEMETRY_FLAG_TX_DROPPED; /* told in the next frame that gets through */
        return;
    }
    memcpy(tx + tx_n, frame, (size_t)n);
    tx_n = (uint16_t)(tx_n + n);
    s->flags = 0;
}

uint16_t telemetry_top_up(uint32_t sci_base)
{
    uint16_t room = (uint16_t)(FIFO_DEPTH - SCI_getTxFIFOStatus(sci_base));
    uint16_t n = room < tx_n ? room : tx_n;
    for (uint16_t i = 0; i < n; i++) SCI_writeCharNonBlocking(sci_base, tx[i]);
    memmove(tx, tx + n, tx_n - n);
    tx_n = (uint16_t)(tx_n - n);
    return tx_n < FIFO_DEPTH ? tx_n : FIFO_DEPTH;
}
