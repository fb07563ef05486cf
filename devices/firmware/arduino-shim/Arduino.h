#pragma once
// Declarations-only stand-in for the Arduino SAM core (Arduino Due) API the
// sketch uses, with the core's own signatures (cores/arduino: wiring*.h,
// UARTClass/Print, variants/arduino_due_x/variant.h), so that
// check-compile.sh type-checks the real sketch without the core installed.
// Nothing here is defined: the check compiles, it never links.
#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef uint8_t byte;
typedef bool boolean;

#define HIGH 0x1
#define LOW 0x0
#define INPUT 0x0
#define OUTPUT 0x1
#define INPUT_PULLUP 0x2

// WInterrupts.h: interrupt modes; on the Due every pin can interrupt and
// digitalPinToInterrupt(p) is p itself.
#define CHANGE 2
#define FALLING 3
#define RISING 4
#define digitalPinToInterrupt(p) (p)
typedef void (*voidFuncPtr)(void);
extern void attachInterrupt(uint32_t pin, void (*callback)(void), uint32_t mode);
extern void detachInterrupt(uint32_t pin);

enum BitOrder { LSBFIRST = 0, MSBFIRST = 1 };

// variant.h: the Due's analog inputs are digital pin numbers 54..65.
static const uint8_t A0 = 54;
static const uint8_t A1 = 55;
static const uint8_t A2 = 56;
static const uint8_t A3 = 57;

extern void pinMode(uint32_t ulPin, uint32_t ulMode);
extern void digitalWrite(uint32_t ulPin, uint32_t ulVal);
extern int digitalRead(uint32_t ulPin);
extern uint32_t analogRead(uint32_t ulPin);
extern void analogReadResolution(int res);
extern uint32_t millis(void);
extern uint32_t micros(void);
extern void delay(uint32_t dwMs);
void delayMicroseconds(uint32_t usec);  // static inline in the core

class Print {
public:
    virtual ~Print() {}
    virtual size_t write(uint8_t) = 0;
    virtual size_t write(const uint8_t* buffer, size_t size);
    size_t write(const char* str);
};

class Stream : public Print {
public:
    virtual int available() = 0;
    virtual int read() = 0;
    virtual int peek() = 0;
    virtual void flush() = 0;
};

// The programming port's UART (UARTClass in the core).
class UARTClass : public Stream {
public:
    void begin(const uint32_t dwBaudRate);
    void end();
    int available() override;
    int read() override;
    int peek() override;
    void flush() override;
    size_t write(const uint8_t c) override;
    using Print::write;
    operator bool() { return true; }
};
extern UARTClass Serial;

// The sketch's two entry points, as the Arduino builder declares them.
void setup(void);
void loop(void);
