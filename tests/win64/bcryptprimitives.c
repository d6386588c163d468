/* Test-only stand-in for bcryptprimitives.dll, which Wine 8.0 lacks and every Windows 10+ has.
 * Rust's standard library may import its ProcessPrng; this one fills the buffer from advapi32's
 * RtlGenRandom (SystemFunction036). tests/c_master/test_win64.py builds it with mingw-w64 and puts it next to
 * the test executables only; it never goes into an archive (a test asserts that). */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG n = length > 0x10000 ? 0x10000 : (ULONG)length;
        if (!SystemFunction036(data, n)) return FALSE;
        data += n;
        length -= n;
    }
    return TRUE;
}
