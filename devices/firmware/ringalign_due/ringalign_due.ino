// RingAlign controller board firmware: Arduino Due, MAX509 quad 8-bit DACs on
// SPI driving the heaters (0-3 V), a UA741 transimpedance amplifier per
// photodiode into the Due's 12-bit ADC. The protocol (parser, limits,
// watchdog) is src/board_protocol.hpp, shared with the host's emulator and
// tested there; this file only binds pins. See ../PROTOCOL.md.
//
// Never open this board's programming port at 1200 baud: that erases it.
#include <SPI.h>

#include "src/board_protocol.hpp"

namespace {

// ---- board configuration: edit for your board, then flash ----
constexpr uint8_t kChannels = 5;          // heaters wired (2 x MAX509 = up to 8)
constexpr uint16_t kCodeLimit = 255;      // highest code allowed: lower it to cap heater voltage
constexpr uint16_t kDacFullScaleMv = 3000;
constexpr uint8_t kDacChipSelect[] = {10, 4};  // one CS per MAX509, DAC A-D = channels 4k..4k+3
constexpr uint8_t kLdacPin = 8;           // common LDAC of every MAX509: a low pulse updates all outputs
constexpr uint8_t kDropAdcPin = A0;       // drop-port TIA output
constexpr uint8_t kThruAdcPin = A1;       // through-port TIA output
constexpr uint16_t kSettleUs = 200;       // heater thermal settling before sampling
// The laser's trigger output, through a level shifter (PROTOCOL.md: the Due's
// pins take at most 3.3 V, the lasers' trigger outputs are 5 V TTL). Any Due
// pin can interrupt; D2 is free of SPI and the DAC selects.
constexpr uint8_t kTriggerPin = 2;

// ---- MAX509 (Maxim 19-0155 Rev 2, 1/96) ----
// Verified on the data sheet's first page (General Description, Features,
// Functional Diagram, Pin Configuration): a 12-bit input shift register feeds
// four 8-bit input registers and four 8-bit DAC registers (double-buffered);
// 10 MHz serial interface, SPI/QSPI with CPOL = CPHA = 0; the asynchronous
// LDAC pin updates every DAC register at once, CLR clears them; DOUT is for
// daisy-chaining; power-on reset sets every register to zero, so the heaters
// are at 0 V from power-up, before setup() runs.
// NOT verified: the text of Table 1 (serial-interface programming commands)
// and the timing figures were not available to us. The word layout below
// (A1 A0 C1 C0 D7..D0, MSB first; C1 C0 = 0 1: load the addressed input
// register only, outputs unchanged; 1 1: load input and DAC register) agrees
// with an independent driver (github.com/mikeboich/clock-ctrl max509.h,
// "DAC_Pre_Load" 0x100, "DAC_Load_Now" 0x300, then an LDAC pulse). Check
// Table 1 of your data sheet before flashing.
constexpr uint8_t kMax509DacsPerChip = 4;
constexpr uint8_t kMax509LoadInputRegister = 0x1;  // C1 C0 = 0 1
constexpr uint32_t kMax509MaxClockHz = 10000000;
// 84 MHz / 21 on the Due: the core's default SPI clock, well under the limit.
constexpr uint32_t kMax509ClockHz = 4000000;

static_assert(kChannels <= kMax509DacsPerChip * sizeof kDacChipSelect, "more heaters than MAX509 outputs");
static_assert(kMax509ClockHz <= kMax509MaxClockHz, "SPI clock above the MAX509's 10 MHz");

// The 12-bit word, right-aligned in 16 bits: A1 A0 (DAC A-D), C1 C0, D7..D0.
constexpr uint16_t max509Word(uint8_t dac, uint8_t control, uint8_t code) {
    return static_cast<uint16_t>(((dac & 3u) << 10) | ((control & 3u) << 8) | code);
}
static_assert(max509Word(0, kMax509LoadInputRegister, 0) == 0x100, "DAC A, load input register, code 0");
static_assert(max509Word(3, kMax509LoadInputRegister, 0xab) == 0xdab, "DAC D, load input register, code 0xab");

// SPI mode 0: DIN sampled on the rising SCLK edge, clock idle low.
const SPISettings kMax509Spi(kMax509ClockHz, MSBFIRST, SPI_MODE0);

class DuePins : public ringalign_fw::BoardHardware {
public:
    void begin() {
        // LDAC and every CS high (inactive) before SPI starts clocking.
        pinMode(kLdacPin, OUTPUT);
        digitalWrite(kLdacPin, HIGH);
        for (uint8_t cs : kDacChipSelect) {
            pinMode(cs, OUTPUT);
            digitalWrite(cs, HIGH);
        }
        SPI.begin();  // the chip selects stay ordinary outputs: the SAM core leaves CS to the sketch
        analogReadResolution(12);
    }
    void applyCodes(const uint16_t* codes, int count) override {
        SPI.beginTransaction(kMax509Spi);
        for (int ch = 0; ch < count && ch < kChannels; ++ch) {
            const uint8_t cs = kDacChipSelect[ch / kMax509DacsPerChip];
            digitalWrite(cs, LOW);
            // 16 clocks for a 12-bit register: the 4 leading zeros pass
            // through to DOUT and the last 12 bits are latched when CS rises.
            SPI.transfer16(max509Word(ch % kMax509DacsPerChip, kMax509LoadInputRegister, codes[ch] & 0xff));
            digitalWrite(cs, HIGH);
        }
        SPI.endTransaction();
        // Only now do the outputs change, all together (SETALL is one step).
        digitalWrite(kLdacPin, LOW);
        delayMicroseconds(1);
        digitalWrite(kLdacPin, HIGH);
    }
    void settle(uint16_t microseconds) override { delayMicroseconds(microseconds); }
    void sampleAdc(uint32_t samples, uint32_t* dropSum, uint32_t* thruSum) override {
        uint32_t d = 0, t = 0;
        for (uint32_t i = 0; i < samples; ++i) {
            d += analogRead(kDropAdcPin);
            t += analogRead(kThruAdcPin);
        }
        *dropSum = d;
        *thruSum = t;
    }
    uint32_t nowMs() override { return millis(); }
};

class SerialOut : public ringalign_fw::ReplySink {
public:
    void write(const char* bytes, size_t count) override { Serial.write(reinterpret_cast<const uint8_t*>(bytes), count); }
};

ringalign_fw::BoardConfig makeConfig() {
    ringalign_fw::BoardConfig c;
    c.name = "ringalign-due";
    c.channels = kChannels;
    c.dacBits = 8;
    c.dacFullScaleMv = kDacFullScaleMv;
    c.adcBits = 12;
    c.adcRefMv = 3300;
    c.codeLimit = kCodeLimit;
    c.settleUs = kSettleUs;
    return c;
}

DuePins pins;
SerialOut out;
ringalign_fw::BoardProtocol* protocol = nullptr;

// Each rising edge of the trigger: one reading of both photodiodes while a
// capture is armed (BoardProtocol::triggerEdge, which ignores edges otherwise).
// An edge that comes while the previous one is still being sampled waits as a
// pending interrupt; a third one is lost, so edges must be further apart than
// samples x 2 conversions (PROTOCOL.md, Triggered capture).
void onTriggerEdge() {
    if (protocol) protocol->triggerEdge();
}

}  // namespace

void setup() {
    pins.begin();
    static ringalign_fw::BoardProtocol instance(makeConfig(), pins, out);  // heaters to 0 V here
    protocol = &instance;
    pinMode(kTriggerPin, INPUT);  // driven by the level shifter; its pull-down holds it low without a cable
    attachInterrupt(digitalPinToInterrupt(kTriggerPin), onTriggerEdge, RISING);
    Serial.begin(115200);
}

void loop() {
    while (Serial.available() > 0) protocol->feed(static_cast<char>(Serial.read()));
    protocol->tick();
}
