/* The CAN modules as driverlib's can.h names them: 32 message objects numbered 1..32, each a
 * transmit or a receive object with an identifier, a mask and flags; interrupts per object on
 * interrupt line 0 or 1; the status register; the error counters of the kernel's protocol
 * engine. The F28379D's DCAN searches receive objects from 1 up; the F28335's eCAN (the same
 * calls here) from 32 down. Data arrays hold one byte per uint16_t, as on the C28x. */
#ifndef HIL_CAN_H
#define HIL_CAN_H

#include "hil/base.h"

#define CAN_MSG_OBJ_NO_FLAGS 0x00000000U
#define CAN_MSG_OBJ_USE_ID_FILTER 0x00000001U
#define CAN_MSG_OBJ_FIFO 0x00000002U
#define CAN_MSG_OBJ_TX_INT_ENABLE 0x00000800U
#define CAN_MSG_OBJ_RX_INT_ENABLE 0x00000400U
#define CAN_MSG_OBJ_USE_EXT_FILTER 0x80000000U
#define CAN_MSG_OBJ_USE_DIR_FILTER 0x40000000U

#define CAN_INT_IE0 0x00000002UL
#define CAN_INT_STATUS 0x00000004UL
#define CAN_INT_ERROR 0x00000008UL
#define CAN_INT_IE1 0x00020000UL

#define CAN_GLOBAL_INT_CANINT0 0x0001U
#define CAN_GLOBAL_INT_CANINT1 0x0002U
#define CAN_INT_INT0ID_STATUS 0x8000U

#define CAN_STATUS_LEC_MSK 0x00000007U
#define CAN_STATUS_LEC_NONE 0x00000000U
#define CAN_STATUS_LEC_STUFF 0x00000001U
#define CAN_STATUS_LEC_FORM 0x00000002U
#define CAN_STATUS_LEC_ACK 0x00000003U
#define CAN_STATUS_LEC_BIT1 0x00000004U
#define CAN_STATUS_LEC_BIT0 0x00000005U
#define CAN_STATUS_LEC_CRC 0x00000006U
#define CAN_STATUS_TXOK 0x00000008U
#define CAN_STATUS_RXOK 0x00000010U
#define CAN_STATUS_EPASS 0x00000020U
#define CAN_STATUS_EWARN 0x00000040U
#define CAN_STATUS_BUS_OFF 0x00000080U
#define CAN_STATUS_PERR 0x00000100U

#define CAN_TEST_SILENT 0x0008U
#define CAN_TEST_LBACK 0x0010U
#define CAN_TEST_EXL 0x0100U

typedef enum { CAN_MSG_FRAME_STD, CAN_MSG_FRAME_EXT } CAN_MsgFrameType;
typedef enum {
    CAN_MSG_OBJ_TYPE_TX,
    CAN_MSG_OBJ_TYPE_TX_REMOTE,
    CAN_MSG_OBJ_TYPE_RX,
    CAN_MSG_OBJ_TYPE_RXTX_REMOTE
} CAN_MsgObjType;
typedef enum { CAN_CLOCK_SOURCE_SYS, CAN_CLOCK_SOURCE_XTAL, CAN_CLOCK_SOURCE_AUX } CAN_ClockSource;

#define HIL_CAN(call, ...) hil_##call(HIL_SITE(#call), __VA_ARGS__)
void hil_CAN_initModule(HilSite site, uint32_t base);
#define CAN_initModule(base) HIL_CAN(CAN_initModule, base)
void hil_CAN_selectClockSource(HilSite site, uint32_t base, CAN_ClockSource source);
#define CAN_selectClockSource(base, source) HIL_CAN(CAN_selectClockSource, base, source)
void hil_CAN_setBitRate(HilSite site, uint32_t base, uint32_t clock, uint32_t bitRate,
                        uint16_t bitTime);
#define CAN_setBitRate(base, clock, rate, bitTime) \
    HIL_CAN(CAN_setBitRate, base, clock, rate, bitTime)
void hil_CAN_setBitTiming(HilSite site, uint32_t base, uint16_t prescaler,
                          uint16_t prescalerExtension, uint16_t tSeg1, uint16_t tSeg2,
                          uint16_t sjw);
#define CAN_setBitTiming(base, p, pe, t1, t2, sjw) HIL_CAN(CAN_setBitTiming, base, p, pe, t1, t2, sjw)
void hil_CAN_startModule(HilSite site, uint32_t base);
#define CAN_startModule(base) HIL_CAN(CAN_startModule, base)
void hil_CAN_setupMessageObject(HilSite site, uint32_t base, uint32_t objID, uint32_t msgID,
                                CAN_MsgFrameType frame, CAN_MsgObjType msgType,
                                uint32_t msgIDMask, uint32_t flags, uint16_t msgLen);
#define CAN_setupMessageObject(base, obj, id, frame, type, mask, flags, len) \
    HIL_CAN(CAN_setupMessageObject, base, obj, id, frame, type, mask, flags, len)
void hil_CAN_sendMessage(HilSite site, uint32_t base, uint32_t objID, uint16_t msgLen,
                         const uint16_t *msgData);
#define CAN_sendMessage(base, obj, len, data) HIL_CAN(CAN_sendMessage, base, obj, len, data)
bool hil_CAN_readMessage(HilSite site, uint32_t base, uint32_t objID, uint16_t *msgData);
#define CAN_readMessage(base, obj, data) HIL_CAN(CAN_readMessage, base, obj, data)
void hil_CAN_clearMessage(HilSite site, uint32_t base, uint32_t objID);
#define CAN_clearMessage(base, obj) HIL_CAN(CAN_clearMessage, base, obj)
void hil_CAN_enableInterrupt(HilSite site, uint32_t base, uint32_t intFlags);
#define CAN_enableInterrupt(base, flags) HIL_CAN(CAN_enableInterrupt, base, flags)
void hil_CAN_disableInterrupt(HilSite site, uint32_t base, uint32_t intFlags);
#define CAN_disableInterrupt(base, flags) HIL_CAN(CAN_disableInterrupt, base, flags)
void hil_CAN_setInterruptMux(HilSite site, uint32_t base, uint32_t mux);
#define CAN_setInterruptMux(base, mux) HIL_CAN(CAN_setInterruptMux, base, mux)
uint32_t hil_CAN_getInterruptMux(HilSite site, uint32_t base);
#define CAN_getInterruptMux(base) HIL_CAN(CAN_getInterruptMux, base)
void hil_CAN_enableGlobalInterrupt(HilSite site, uint32_t base, uint16_t intLineMask);
#define CAN_enableGlobalInterrupt(base, mask) HIL_CAN(CAN_enableGlobalInterrupt, base, mask)
void hil_CAN_disableGlobalInterrupt(HilSite site, uint32_t base, uint16_t intLineMask);
#define CAN_disableGlobalInterrupt(base, mask) HIL_CAN(CAN_disableGlobalInterrupt, base, mask)
bool hil_CAN_getGlobalInterruptStatus(HilSite site, uint32_t base, uint16_t intLineMask);
#define CAN_getGlobalInterruptStatus(base, mask) HIL_CAN(CAN_getGlobalInterruptStatus, base, mask)
void hil_CAN_clearGlobalInterruptStatus(HilSite site, uint32_t base, uint16_t intLineMask);
#define CAN_clearGlobalInterruptStatus(base, mask) \
    HIL_CAN(CAN_clearGlobalInterruptStatus, base, mask)
uint32_t hil_CAN_getInterruptCause(HilSite site, uint32_t base);
#define CAN_getInterruptCause(base) HIL_CAN(CAN_getInterruptCause, base)
void hil_CAN_clearInterruptStatus(HilSite site, uint32_t base, uint32_t intClr);
#define CAN_clearInterruptStatus(base, clr) HIL_CAN(CAN_clearInterruptStatus, base, clr)
uint32_t hil_CAN_getStatus(HilSite site, uint32_t base);
#define CAN_getStatus(base) HIL_CAN(CAN_getStatus, base)
uint32_t hil_CAN_getNewDataFlags(HilSite site, uint32_t base);
#define CAN_getNewDataFlags(base) HIL_CAN(CAN_getNewDataFlags, base)
uint32_t hil_CAN_getTxRequests(HilSite site, uint32_t base);
#define CAN_getTxRequests(base) HIL_CAN(CAN_getTxRequests, base)
bool hil_CAN_getErrorCount(HilSite site, uint32_t base, uint32_t *rxCount, uint32_t *txCount);
#define CAN_getErrorCount(base, rx, tx) HIL_CAN(CAN_getErrorCount, base, rx, tx)
void hil_CAN_enableTestMode(HilSite site, uint32_t base, uint16_t mode);
#define CAN_enableTestMode(base, mode) HIL_CAN(CAN_enableTestMode, base, mode)
void hil_CAN_disableTestMode(HilSite site, uint32_t base);
#define CAN_disableTestMode(base) HIL_CAN(CAN_disableTestMode, base)
void hil_CAN_enableRetry(HilSite site, uint32_t base);
#define CAN_enableRetry(base) HIL_CAN(CAN_enableRetry, base)
void hil_CAN_disableRetry(HilSite site, uint32_t base);
#define CAN_disableRetry(base) HIL_CAN(CAN_disableRetry, base)

/* its transmit request: a receive object's (TX_REMOTE, RX) sends a remote frame */
void hil_CAN_sendRemoteRequestMessage(HilSite site, uint32_t base, uint32_t objID);
#define CAN_sendRemoteRequestMessage(base, objID) \
    HIL_CAN(CAN_sendRemoteRequestMessage, base, objID)
HIL_NOT_EMULATED(CAN_transferMessage);
HIL_NOT_EMULATED(CAN_setupMessageObjectFIFO);
HIL_NOT_EMULATED(CAN_enableAutoBusOn);
HIL_NOT_EMULATED(CAN_setAutoBusOnTime);
HIL_NOT_EMULATED(CAN_enableDMARequests);
HIL_NOT_EMULATED(CAN_initRAM);
HIL_NOT_EMULATED(CAN_readMessageWithID);

#endif
