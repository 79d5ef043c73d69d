/* Peripherals the emulated boards do not have: their common driverlib calls are declared so
 * that calling one is a build error naming it ("... is not emulated by hil-bench"), not an
 * implicit declaration and a link error. ePWM is not modelled (docs/c-firmware.md says what an
 * ePWM-triggered ADC conversion does instead). */
#ifndef HIL_NOT_EMULATED_H
#define HIL_NOT_EMULATED_H

#include "hil/base.h"

HIL_NOT_EMULATED(EPWM_setTimeBasePeriod);
HIL_NOT_EMULATED(EPWM_setTimeBaseCounter);
HIL_NOT_EMULATED(EPWM_setTimeBaseCounterMode);
HIL_NOT_EMULATED(EPWM_setClockPrescaler);
HIL_NOT_EMULATED(EPWM_setCounterCompareValue);
HIL_NOT_EMULATED(EPWM_setActionQualifierAction);
HIL_NOT_EMULATED(EPWM_enableADCTrigger);
HIL_NOT_EMULATED(EPWM_setADCTriggerSource);
HIL_NOT_EMULATED(EPWM_setADCTriggerEventPrescale);
HIL_NOT_EMULATED(EPWM_enableInterrupt);
HIL_NOT_EMULATED(EPWM_setInterruptSource);
HIL_NOT_EMULATED(EPWM_clearEventTriggerInterruptFlag);
HIL_NOT_EMULATED(EPWM_setPhaseShift);
HIL_NOT_EMULATED(EPWM_enablePhaseShiftLoad);
HIL_NOT_EMULATED(EPWM_setSyncOutPulseMode);
HIL_NOT_EMULATED(EPWM_setDeadBandDelayMode);
HIL_NOT_EMULATED(HRPWM_setMEPEdgeSelect);
HIL_NOT_EMULATED(ECAP_setCaptureMode);
HIL_NOT_EMULATED(ECAP_getEventTimeStamp);
HIL_NOT_EMULATED(ECAP_enableInterrupt);
HIL_NOT_EMULATED(EQEP_setDecoderConfig);
HIL_NOT_EMULATED(EQEP_setPositionCounterConfig);
HIL_NOT_EMULATED(EQEP_getPosition);
HIL_NOT_EMULATED(EQEP_enableModule);
HIL_NOT_EMULATED(DMA_initController);
HIL_NOT_EMULATED(DMA_configAddresses);
HIL_NOT_EMULATED(DMA_configBurst);
HIL_NOT_EMULATED(DMA_configTransfer);
HIL_NOT_EMULATED(DMA_startChannel);
HIL_NOT_EMULATED(I2C_initMaster);
HIL_NOT_EMULATED(I2C_setSlaveAddress);
HIL_NOT_EMULATED(I2C_putData);
HIL_NOT_EMULATED(I2C_getData);
HIL_NOT_EMULATED(I2C_sendStartCondition);
HIL_NOT_EMULATED(I2C_sendStopCondition);
HIL_NOT_EMULATED(DAC_setShadowValue);
HIL_NOT_EMULATED(DAC_enableOutput);
HIL_NOT_EMULATED(CMPSS_enableModule);
HIL_NOT_EMULATED(SDFM_setFilterType);
HIL_NOT_EMULATED(CLA_mapTaskVector);
HIL_NOT_EMULATED(CLA_forceTasks);
HIL_NOT_EMULATED(MemCfg_setCLAMemType);
HIL_NOT_EMULATED(Flash_initModule);
HIL_NOT_EMULATED(IPC_sendCommand);
HIL_NOT_EMULATED(XBAR_setInputPin);
HIL_NOT_EMULATED(XBAR_setOutputMux);
HIL_NOT_EMULATED(MCBSP_setTxDataSize);
HIL_NOT_EMULATED(EMIF_setAsyncTimingParams);

#endif
