/* ProcessPrng for Wine 8.0, whose bcryptprimitives.dll lacks it.
 *
 * Rust's standard library on Windows draws its random bytes (HashMap seeds) from
 * bcryptprimitives.dll!ProcessPrng, which every Windows 10 and 11 has; Wine added it in 9.x.
 * The win64 tests put this one-function DLL next to marths.exe and tell Wine to prefer it
 * (WINEDLLOVERRIDES=bcryptprimitives=n): ProcessPrng(data, len) fills data with len random
 * bytes from RtlGenRandom (advapi32!SystemFunction036) and returns TRUE. Nothing of it ships:
 * the FMUs run on real Windows with the system DLL. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len)
{
    while (len > 0) {
        ULONG n = len > 0x10000000 ? 0x10000000 : (ULONG)len;
        if (!SystemFunction036(data, n))
            return FALSE;
        data += n;
        len -= n;
    }
    return TRUE;
}
