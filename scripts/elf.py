"""A small ELF reader (32 and 64 bit, little endian): section sizes and the symbol table.

Used by scripts/arm_report.py for the code-size table and the marker addresses, so that the
report needs no binutils for the target.
"""
import struct


class Elf:
    def __init__(self, path):
        with open(path, "rb") as f:
            self.data = f.read()
        d = self.data
        if d[:4] != b"\x7fELF" or d[5] != 1:
            raise ValueError(f"{path}: not a little-endian ELF file")
        self.bits = 64 if d[4] == 2 else 32
        if self.bits == 64:
            shoff, = struct.unpack_from("<Q", d, 0x28)
            shentsize, shnum, shstrndx = struct.unpack_from("<HHH", d, 0x3A)
        else:
            shoff, = struct.unpack_from("<I", d, 0x20)
            shentsize, shnum, shstrndx = struct.unpack_from("<HHH", d, 0x2E)
        self.sections = []
        for i in range(shnum):
            o = shoff + i * shentsize
            if self.bits == 64:
                name, typ, flags, addr, off, size, link, info, align, entsize = struct.unpack_from("<IIQQQQIIQQ", d, o)
            else:
                name, typ, flags, addr, off, size, link, info, align, entsize = struct.unpack_from("<IIIIIIIIII", d, o)
            self.sections.append(dict(name=name, type=typ, flags=flags, addr=addr, offset=off, size=size, link=link, entsize=entsize))
        strtab = self.sections[shstrndx]
        for s in self.sections:
            s["name"] = self._str(strtab["offset"], s["name"])

    def _str(self, base, off):
        end = self.data.index(b"\0", base + off)
        return self.data[base + off:end].decode("utf-8", "replace")

    def size(self, name):
        """Size of the named section (0 when absent)."""
        return sum(s["size"] for s in self.sections if s["name"] == name)

    def symbols(self):
        """(name, value, size) of every symbol of .symtab."""
        out = []
        for s in self.sections:
            if s["type"] != 2:  # SHT_SYMTAB
                continue
            strtab = self.sections[s["link"]]
            for o in range(s["offset"], s["offset"] + s["size"], s["entsize"]):
                if self.bits == 64:
                    name, info, other, shndx, value, size = struct.unpack_from("<IBBHQQ", self.data, o)
                else:
                    name, value, size, info, other, shndx = struct.unpack_from("<IIIBBH", self.data, o)
                if name:
                    out.append((self._str(strtab["offset"], name), value, size))
        return out

    def symbol(self, name):
        """Address of a symbol (the Thumb bit cleared), or None."""
        for n, v, _ in self.symbols():
            if n == name:
                return v & ~1
        return None
