/*
 * Text echoed in one-line messages (include/pneudrive/io.h): a file name, an option value or a
 * key may hold newlines, control characters or bytes that are not UTF-8; shown escaped, a
 * message stays one printable line whatever it quotes.
 */
#include <stdio.h>
#include <string.h>

#include "pneudrive/io.h"

/* Length of the valid UTF-8 sequence at s (n bytes left), 0 if invalid: no overlong forms, no
 * surrogates, nothing above U+10FFFF. */
static size_t utf8_len(const unsigned char *s, size_t n) {
  unsigned char b = s[0];
  size_t len;
  unsigned long cp;
  if (b < 0x80) return 1;
  if (b >= 0xC2 && b <= 0xDF) len = 2, cp = b & 0x1F;
  else if (b >= 0xE0 && b <= 0xEF) len = 3, cp = b & 0x0F;
  else if (b >= 0xF0 && b <= 0xF4) len = 4, cp = b & 0x07;
  else return 0;
  if (n < len) return 0;
  for (size_t k = 1; k < len; ++k) {
    if ((s[k] & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (s[k] & 0x3F);
  }
  if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) ||
      (cp >= 0xD800 && cp < 0xE000))
    return 0;
  return len;
}

char *pneu_text_escape(const char *in, size_t len, char *out, size_t size) {
  if (!out || size == 0) return out;
  size_t o = 0;
  const unsigned char *s = (const unsigned char *)(in ? in : "");
  if (!in) len = 0;
  for (size_t i = 0; i < len;) {
    char piece[8];
    size_t plen, step = utf8_len(s + i, len - i);
    if (step == 1 && (s[i] < 0x20 || s[i] == 0x7f)) {
      const char *named = s[i] == '\n' ? "\\n" : s[i] == '\r' ? "\\r" : s[i] == '\t' ? "\\t" : NULL;
      if (named)
        plen = (size_t)snprintf(piece, sizeof piece, "%s", named);
      else
        plen = (size_t)snprintf(piece, sizeof piece, "\\x%02X", s[i]);
    } else if (step == 0) {
      plen = (size_t)snprintf(piece, sizeof piece, "\\x%02X", s[i]);
      step = 1;
    } else {
      memcpy(piece, s + i, step);
      plen = step;
    }
    if (o + plen >= size) break;
    memcpy(out + o, piece, plen);
    o += plen;
    i += step;
  }
  out[o] = '\0';
  return out;
}

int pneu_text_is_clean(const char *in, size_t len) {
  const unsigned char *s = (const unsigned char *)in;
  for (size_t i = 0; i < len;) {
    size_t step = utf8_len(s + i, len - i);
    if (step == 0 || (step == 1 && (s[i] < 0x20 || s[i] == 0x7f))) return 0;
    i += step;
  }
  return 1;
}
