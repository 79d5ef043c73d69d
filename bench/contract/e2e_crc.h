/* The E2E checksum of the bench's DBC convention (docs/dbc-conventions.md): CRC-8/SAE-J1850
 * (polynomial 0x1D, initial value 0xFF, final XOR 0xFF, not reflected) over the low byte of
 * the arbitration ID and every payload byte but the checksum's. The one implementation:
 * Python's (bench/contract/_e2e.c) and the board model's, which rewrites protected frames
 * for the E2E faults (firmware_emulators/c_board/src/model_e2e.c), both include it. */
#ifndef HIL_E2E_CRC_H
#define HIL_E2E_CRC_H

#include <stddef.h>
#include <stdint.h>

static inline uint8_t hil_crc8_step(uint8_t crc)
{
    for (int bit = 0; bit < 8; bit++)
        crc = (uint8_t)(crc & 0x80U ? (uint8_t)(crc << 1) ^ 0x1DU : (uint8_t)(crc << 1));
    return crc;
}

/* the running CRC after ``n`` more bytes (start from 0xFF; XOR the end with 0xFF) */
static inline uint8_t hil_crc8_update(uint8_t crc, const uint8_t *data, size_t n)
{
    for (size_t i = 0; i < n; i++) crc = hil_crc8_step(crc ^ data[i]);
    return crc;
}

/* the checksum byte of a frame: its ID's low byte, then the payload without byte ``index`` */
static inline uint8_t hil_e2e_checksum(uint32_t id, const uint8_t *payload, size_t length,
                                       size_t index)
{
    uint8_t low = (uint8_t)(id & 0xFFU);
    uint8_t crc = hil_crc8_update(0xFFU, &low, 1);
    for (size_t i = 0; i < length; i++)
        if (i != index) crc = hil_crc8_update(crc, payload + i, 1);
    return crc ^ 0xFFU;
}

#endif
