#pragma once
// Declarations-only stand-in for the Arduino SAM core's SPI library
// (libraries/SPI/SPI.h): the same names, mode values and overloads, so the
// sketch type-checks as it would against the core. See Arduino.h.
#include "Arduino.h"

// The SAM core's mode values differ from AVR's: the SAM SPI's NCPHA bit is
// the inverse of CPHA.
#define SPI_MODE0 0x02
#define SPI_MODE1 0x00
#define SPI_MODE2 0x03
#define SPI_MODE3 0x01

enum SPITransferMode { SPI_CONTINUE, SPI_LAST };

class SPISettings {
public:
    SPISettings(uint32_t clock, BitOrder bitOrder, uint8_t dataMode);
    SPISettings();
};

class SPIClass {
public:
    void begin(void);
    void begin(uint8_t _pin);
    void end(void);
    void beginTransaction(SPISettings settings);
    void beginTransaction(uint8_t pin, SPISettings settings);
    void endTransaction(void);
    byte transfer(uint8_t _data, SPITransferMode _mode = SPI_LAST);
    byte transfer(byte _channel, uint8_t _data, SPITransferMode _mode = SPI_LAST);
    uint16_t transfer16(uint16_t _data, SPITransferMode _mode = SPI_LAST);
    uint16_t transfer16(byte _pin, uint16_t _data, SPITransferMode _mode = SPI_LAST);
};
extern SPIClass SPI;
