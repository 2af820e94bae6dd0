#!/usr/bin/python3
"""Writes tests/fixtures/clip/tokenizer_cases.json: OpenAI CLIP BPE token ids for diverse strings, and
tests/fixtures/clip/unicode_python.json: Python's str.lower(), str.isspace() and the letter/number classes.

The reference is OpenAI's clip/simple_tokenizer.py + clip.tokenize (context 77, truncate=True). Neither it nor
the `regex` and `ftfy` modules are installed, so its algorithm is re-implemented here with the standard
library only:
  - cleaning: html.unescape twice, strip, re.sub(r'\\s+', ' ') and strip, then str.lower();
    ftfy.fix_text is NOT applied (the cases below are text it leaves unchanged: NFC, straight quotes,
    no mojibake, ligatures, full-width forms or control characters);
  - pre-tokenisation: the reference pattern
      <\\|startoftext\\|>|<\\|endoftext\\|>|'s|'t|'re|'ve|'m|'ll|'d|[\\p{L}]+|[\\p{N}]|[^\\s\\p{L}\\p{N}]+
    (regex module, IGNORECASE) matched by hand, leftmost-first like a regex engine, with \\p{L} and \\p{N}
    from unicodedata.category (L*, N*), \\s from str.isspace(), and IGNORECASE's simple case folding for the
    contraction letters (only U+017F LONG S folds onto one of them among lower-case text);
  - byte-to-unicode table, BPE with merge ranks, start 49406 / end 49407, truncation keeping the end token.
Run: /usr/bin/python3 scripts/fixtures_tokenizer.py [path/to/bpe_simple_vocab_16e6.txt.gz]
"""
import gzip
import html
import json
import os
import re
import sys
import unicodedata

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "tests", "fixtures", "clip")
VOCAB = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "..", "shared", "clip", "bpe_simple_vocab_16e6.txt.gz")


def bytes_to_unicode():
    bs = list(range(ord("!"), ord("~") + 1)) + list(range(ord("¡"), ord("¬") + 1)) + list(range(ord("®"), ord("ÿ") + 1))
    cs = bs[:]
    n = 0
    for b in range(256):
        if b not in bs:
            bs.append(b)
            cs.append(256 + n)
            n += 1
    return dict(zip(bs, [chr(c) for c in cs]))


def is_letter(c):
    return unicodedata.category(c).startswith("L")


def is_number(c):
    return unicodedata.category(c).startswith("N")


CONTRACTIONS = ["s", "t", "re", "ve", "m", "ll", "d"]  # after the apostrophe, in the pattern's order


def matches_literal(text, i, literal):
    """IGNORECASE literal match on lower-case text: only U+017F LONG S folds onto an ASCII letter."""
    seg = text[i:i + len(literal)]
    return len(seg) == len(literal) and all(a == b or (a == "\u017f" and b == "s") for a, b in zip(seg, literal))


def pretokenize(text):
    out, i, n = [], 0, len(text)
    while i < n:
        matched = None
        for literal in ["<|startoftext|>", "<|endoftext|>"] + ["'" + t for t in CONTRACTIONS]:
            if matches_literal(text, i, literal):
                matched = text[i:i + len(literal)]
                break
        if matched is None:
            c = text[i]
            j = i + 1
            if is_letter(c):
                while j < n and is_letter(text[j]):
                    j += 1
            elif is_number(c):
                pass
            elif not c.isspace():
                while j < n and not (text[j].isspace() or is_letter(text[j]) or is_number(text[j])):
                    j += 1
            else:
                i += 1
                continue
            matched = text[i:j]
        out.append(matched)
        i += len(matched)
    return out


def clean(text):
    text = html.unescape(html.unescape(text)).strip()
    return re.sub(r"\s+", " ", text).strip().lower()


class Tokenizer:
    def __init__(self, path):
        self.byte_encoder = bytes_to_unicode()
        merges = gzip.open(path).read().decode("utf-8").split("\n")[1:49152 - 256 - 2 + 1]
        merges = [tuple(m.split()) for m in merges]
        vocab = list(self.byte_encoder.values())
        vocab = vocab + [v + "</w>" for v in vocab]
        vocab += ["".join(m) for m in merges] + ["<|startoftext|>", "<|endoftext|>"]
        self.encoder = dict(zip(vocab, range(len(vocab))))
        self.ranks = dict(zip(merges, range(len(merges))))

    def bpe(self, token):
        if token in ("<|startoftext|>", "<|endoftext|>"):
            return [token]
        word = list(token[:-1]) + [token[-1] + "</w>"]
        while len(word) > 1:
            pairs = set(zip(word, word[1:]))
            best = min(pairs, key=lambda p: self.ranks.get(p, float("inf")))
            if best not in self.ranks:
                break
            merged, i = [], 0
            while i < len(word):
                if i + 1 < len(word) and (word[i], word[i + 1]) == best:
                    merged.append(word[i] + word[i + 1])
                    i += 2
                else:
                    merged.append(word[i])
                    i += 1
            word = merged
        return word

    def encode(self, text):
        ids = []
        for token in pretokenize(clean(text)):
            if token not in ("<|startoftext|>", "<|endoftext|>"):
                token = "".join(self.byte_encoder[b] for b in token.encode("utf-8"))
            ids += [self.encoder[t] for t in self.bpe(token)]
        return ids

    def tokenize(self, text, context=77):
        ids = [49406] + self.encode(text) + [49407]
        if len(ids) > context:
            ids = ids[:context]
            ids[-1] = 49407
        return ids


CASES = [
    "a photo of a cat", "a photo of a dog", "Hello, world!", "",
    "   leading and trailing   spaces   ", "tabs\tand\nnewlines\r\nmixed", "UPPER lower MiXeD",
    "don't can't won't I'm you're we've they'll she'd it's", "DON'T SHOUT IT'S LOUD", "rock'n'roll o'clock",
    "'s 't 're leading apostrophes", "the year 2024, 3.14159 and 1,000,000", "r2d2 c3po a1b2c3", "007 agent",
    "!!! ??? ... --- ***", "email@example.com https://openai.com/clip?x=1&y=2", "(parentheses) [brackets] {braces}",
    "pick up the red block and place it in the bowl", "open the drawer, then close it.",
    "naïve café résumé coöperate", "Ångström Øresund Łódź Škoda", "Straße GROSSE ẞ", "façade jalapeño piñata",
    "Привет, как дела?", "Ελληνικά γράμματα ΟΔΟΣ ΟΔΟΣ.", "ΣΊΣΥΦΟΣ", "日本語のテキスト", "中文字符测试",
    "한국어 텍스트", "مرحبا بالعالم", "שלום עולם", "हिन्दी पाठ", "ภาษาไทย",
    "emoji 😀😃😄 🐱🐶", "family 👨‍👩‍👧‍👦 flag 🇫🇷 thumbs 👍🏽", "♥ ★ ☀ ✓ ∞ ≠ ≤",
    "&amp; &lt;tag&gt; &quot;quoted&quot; &#39;single&#39;", "&amp;lt;double&amp;gt; unescape",
    "&#x1F600; &#128512; &eacute;t&eacute; &nbsp;gap", "&ampersand &notit; &copy2024 &bogus;",
    "&#0; &#x110000; &#128; &#x9f;", "İstanbul DİYARBAKIR", "ǅemal ǈubljana",
    "½ ¾ ² ³ Ⅻ ⑤", "١٢٣ ٤٥٦ ०१२", "full-width ＡＢＣ", "<|startoftext|>inside<|endoftext|>",
    "x<<|endoftext|> special after punctuation", "under_score and-dash and/slash",
    "quotes \"double\" and 'single'", "mid’curly quote", "ĳ ŉ", "e\u0301 combining accent",
    "zero\u200bwidth space", "nbsp\u00a0here and\u3000ideographic", "\u2028line\u2029sep\x1cfs",
    "a" * 100, " ".join(["word"] * 80), "supercalifragilisticexpialidocious antidisestablishmentarianism",
    "ABCDEFGHIJKLMNOPQRSTUVWXYZ abcdefghijklmnopqrstuvwxyz 0123456789",
    "pneumonoultramicroscopicsilicovolcanoconiosis " * 3, "'ſ and 'ſt long s", "<|ſtartoftext|> folded special", "tab\tsep\tvalues 1\t2",
]


# html.unescape cases within what the C++ side implements (numeric references, legacy names, common names).
HTML_CASES = [
    "&amp;", "&amp", "&AMP;", "&ampx", "&ampx;", "&amp;amp;", "&lt;&gt;&quot;&apos;", "&nbsp;&copy;&reg;&eacute;",
    "&eacute", "&eacuteabc", "&notit;", "&notin;", "&not;", "&hellip;&mdash;&ndash;&lsquo;&rsquo;&ldquo;&rdquo;",
    "&euro;&trade;&bull;", "&alpha;&Omega;&sigmaf;", "&hellip", "&bogus;", "&;", "& amp;", "&&amp;", "a&b",
    "&#65;", "&#65", "&#x41;", "&#X41", "&#x1F600;", "&#128512;", "&#0;", "&#13;", "&#128;", "&#x9F;", "&#x81;",
    "&#1;", "&#11;", "&#127;", "&#xFFFE;", "&#x10FFFF;", "&#x110000;", "&#55296;", "&#99999999999999999999;",
    "&#;", "&#x;", "&#xg;", "&#abc", "&#9;&#10;&#12;", "&#x20;", "&" + "a" * 40 + ";", "&copy2024",
    "&frac12;&frac14", "&sup2;&sup3", "&Aacute;&aacute;&AElig;", "text &amp; more &lt;b&gt;bold&lt;/b&gt;",
    "&amp\r;", "&ampé", "&\u00e9acute;",
]


def ranges(pred):
    out, start = [], None
    for cp in range(0x110000 + 1):
        ok = cp < 0x110000 and not (0xD800 <= cp <= 0xDFFF) and pred(chr(cp))
        if ok and start is None:
            start = cp
        elif not ok and start is not None:
            out.append([start, cp - 1])
            start = None
    return out


def write_unicode():
    chars = [chr(cp) for cp in range(0x110000) if not (0xD800 <= cp <= 0xDFFF)]
    lower = {str(ord(c)): c.lower() for c in chars if unicodedata.category(c) != "Cn" and c.lower() != c}
    data = {
        "reference": f"Python {sys.version.split()[0]}, Unicode {unicodedata.unidata_version}",
        "assigned": ranges(lambda c: unicodedata.category(c) != "Cn"),
        "lower": lower,
        "space": [ord(c) for c in chars if c.isspace()],
        "letter": ranges(is_letter),
        "number": ranges(is_number),
    }
    with open(os.path.join(OUT, "unicode_python.json"), "w") as f:
        json.dump(data, f, separators=(",", ":"))


def main():
    tok = Tokenizer(VOCAB)
    known = {"a photo of a cat": [49406, 320, 1125, 539, 320, 2368, 49407],
             "a photo of a dog": [49406, 320, 1125, 539, 320, 1929, 49407],
             "Hello, world!": [49406, 3306, 267, 1002, 256, 49407], "": [49406, 49407]}
    for text, ids in known.items():
        assert tok.tokenize(text) == ids, (text, tok.tokenize(text))
    cases = [{"text": t, "ids": tok.tokenize(t), "untruncated_length": len(tok.encode(t)) + 2} for t in CASES]
    html_cases = [{"text": t, "once": html.unescape(t), "twice": html.unescape(html.unescape(t))} for t in HTML_CASES]
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, "tokenizer_cases.json"), "w") as f:
        json.dump({"reference": "OpenAI CLIP simple_tokenizer (re-implemented, ftfy skipped), context 77, truncate",
                   "vocabulary": "bpe_simple_vocab_16e6.txt.gz", "cases": cases,
                   "html_unescape": html_cases}, f, ensure_ascii=False, indent=1)
    write_unicode()


if __name__ == "__main__":
    main()
