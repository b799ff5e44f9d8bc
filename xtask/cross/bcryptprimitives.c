/*
 * A stand-in bcryptprimitives.dll for the wine test only; never shipped in the FMU.
 *
 * Rust's standard library for windows-gnu imports ProcessPrng from bcryptprimitives.dll, which
 * Windows 10 and later have and Wine 8 lacks. This DLL exports ProcessPrng and forwards it to
 * advapi32's SystemFunction036 (RtlGenRandom), so the FMU's DLL loads under wine.
 * xtask/src/win64.rs builds it next to the test program.
 */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG chunk = length > 0x40000000 ? 0x40000000 : (ULONG)length;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
