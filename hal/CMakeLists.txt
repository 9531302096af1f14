# hal/: CAN message set, codec, E2E protection and CAN ports (filled by the CAN/SIL work).
