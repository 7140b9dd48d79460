// A pickled dict of arrays in a .npy file: a pickle writer for one form and a strict reader
// for the subset numpy itself writes (docs of the opcodes: Python's Lib/pickletools.py).
#include "io/npy_dict.h"

#include <cstring>
#include <map>
#include <memory>
#include <set>

#include "io/atomic_file.h"
#include "io/error.h"

namespace partasm::io {

namespace {

// ---- writing ------------------------------------------------------------------------------------

void put_u32(std::string& out, std::uint32_t v) {
    for (int b = 0; b < 4; ++b) out += static_cast<char>((v >> (8 * b)) & 0xff);
}

void put_unicode(std::string& out, const std::string& s) {
    PARTASM_ASSERT(s.size() < (1ull << 31), "pickle: string too long");
    out += 'X';  // BINUNICODE
    put_u32(out, static_cast<std::uint32_t>(s.size()));
    out += s;
}

void put_array(std::string& out, const NpyArray& a) {
    PARTASM_ASSERT(a.data.size() < (1ull << 32), "pickle: array too large for BINBYTES");
    out += "cnumpy\narray\n";    // GLOBAL numpy.array
    out += "cnumpy\nndarray\n";  // GLOBAL numpy.ndarray
    out += '(';                  // MARK: the shape tuple
    for (std::size_t d : a.shape) {
        PARTASM_ASSERT(d < (1ull << 31), "pickle: dimension too large");
        out += 'J';  // BININT
        put_u32(out, static_cast<std::uint32_t>(d));
    }
    out += 't';  // TUPLE
    put_unicode(out, a.descr);
    out += 'B';  // BINBYTES
    put_u32(out, static_cast<std::uint32_t>(a.data.size()));
    out += a.data;
    out += '\x87';  // TUPLE3 (shape, dtype, buffer)
    out += 'R';     // REDUCE: numpy.ndarray(shape, dtype, buffer), read-only over the bytes
    out += '\x85';  // TUPLE1
    out += 'R';     // REDUCE: numpy.array(...), a writable copy
}

// ---- reading ------------------------------------------------------------------------------------

struct Value;
// Values live in the unpickler's arena: a pickle can make cycles (a list appended to itself
// through the memo), which reference counting would leak.
using ValuePtr = Value*;

/// A Python object of the subset: None/bool/int, str, bytes, tuple/list, dict (string keys),
/// a global (by name), a dtype, an array, or a pending array/dtype awaiting its BUILD state.
struct Value {
    enum class Kind { none, integer, string, bytes, tuple, list, dict, global, dtype, array, mark };
    Kind kind = Kind::none;
    long long integer = 0;
    std::string text;                                    // string, bytes, global name, dtype
    std::vector<ValuePtr> items;                         // tuple, list
    std::vector<std::pair<std::string, ValuePtr>> dict;  // dict
    NpyArray array;                                      // array
    bool pending = false;  // _reconstruct / numpy.dtype result awaiting BUILD
    ValuePtr object = nullptr;  // a 0-d object array's element; numpy.dtype: its type string
};

class Unpickler {
public:
    Unpickler(std::string_view bytes, const std::string& what) : in_(bytes), what_(what) {}

    ValuePtr run() {
        for (;;) {
            const auto op = static_cast<unsigned char>(byte());
            switch (op) {
                case 0x80: byte(); break;      // PROTO
                case 0x95: take(8); break;     // FRAME
                case '(': push(make(Value::Kind::mark)); break;
                case '.': {                    // STOP
                    ValuePtr v = pop();
                    return v;
                }
                case 'N': push(make(Value::Kind::none)); break;
                case 0x88: push(integer(1)); break;  // NEWTRUE
                case 0x89: push(integer(0)); break;  // NEWFALSE
                case 'J': push(integer(static_cast<std::int32_t>(u32()))); break;
                case 'K': push(integer(static_cast<unsigned char>(byte()))); break;
                case 'M': push(integer(u16())); break;
                case 0x8a: {  // LONG1: little-endian two's complement
                    const std::size_t n = static_cast<unsigned char>(byte());
                    if (n > 8) fail("integer too large");
                    const std::string_view b = take(n);
                    long long v = 0;
                    for (std::size_t k = 0; k < n; ++k)
                        v |= static_cast<long long>(static_cast<unsigned char>(b[k])) << (8 * k);
                    if (n > 0 && n < 8 && (static_cast<unsigned char>(b[n - 1]) & 0x80))
                        v -= 1ll << (8 * n);
                    push(integer(v));
                    break;
                }
                case 'X': push(text(Value::Kind::string, u32())); break;      // BINUNICODE
                case 0x8c: push(text(Value::Kind::string, u8())); break;      // SHORT_BINUNICODE
                case 0x8d: push(text(Value::Kind::string, u64())); break;     // BINUNICODE8
                case 'B': push(text(Value::Kind::bytes, u32())); break;       // BINBYTES
                case 'C': push(text(Value::Kind::bytes, u8())); break;        // SHORT_BINBYTES
                case 0x8e: push(text(Value::Kind::bytes, u64())); break;      // BINBYTES8
                case 0x96: push(text(Value::Kind::bytes, u64())); break;      // BYTEARRAY8
                case 'T': push(text(Value::Kind::bytes, u32())); break;       // BINSTRING (py2)
                case 'U': push(text(Value::Kind::bytes, u8())); break;        // SHORT_BINSTRING
                case 'c': {                                                   // GLOBAL
                    std::string module = line(), name = line();
                    push(global(module + "." + name));
                    break;
                }
                case 0x93: {  // STACK_GLOBAL
                    ValuePtr name = pop(), module = pop();
                    if (name->kind != Value::Kind::string || module->kind != Value::Kind::string)
                        fail("STACK_GLOBAL of non-strings");
                    push(global(module->text + "." + name->text));
                    break;
                }
                case ')': push(make(Value::Kind::tuple)); break;  // EMPTY_TUPLE
                case ']': push(make(Value::Kind::list)); break;   // EMPTY_LIST
                case '}': push(make(Value::Kind::dict)); break;   // EMPTY_DICT
                case 't': {                                       // TUPLE
                    ValuePtr t = make(Value::Kind::tuple);
                    t->items = pop_to_mark();
                    push(t);
                    break;
                }
                case 0x85: case 0x86: case 0x87: {  // TUPLE1..3
                    ValuePtr t = make(Value::Kind::tuple);
                    t->items.resize(op - 0x84);
                    for (std::size_t k = t->items.size(); k-- > 0;) t->items[k] = pop();
                    push(t);
                    break;
                }
                case 'a': {  // APPEND
                    ValuePtr v = pop();
                    list_top()->items.push_back(v);
                    break;
                }
                case 'e': {  // APPENDS
                    std::vector<ValuePtr> vs = pop_to_mark();
                    ValuePtr l = list_top();
                    l->items.insert(l->items.end(), vs.begin(), vs.end());
                    break;
                }
                case 's': {  // SETITEM
                    ValuePtr v = pop(), k = pop();
                    set_item(dict_top(), k, v);
                    break;
                }
                case 'u': {  // SETITEMS
                    std::vector<ValuePtr> kv = pop_to_mark();
                    if (kv.size() % 2) fail("SETITEMS with an odd count");
                    ValuePtr d = dict_top();
                    for (std::size_t k = 0; k < kv.size(); k += 2) set_item(d, kv[k], kv[k + 1]);
                    break;
                }
                case 'q': memo_put(static_cast<unsigned char>(byte())); break;  // BINPUT
                case 'r': memo_put(u32()); break;                               // LONG_BINPUT
                case 0x94: memo_put(memo_.size()); break;                       // MEMOIZE
                case 'h': memo_get(static_cast<unsigned char>(byte())); break;  // BINGET
                case 'j': memo_get(u32()); break;                               // LONG_BINGET
                case 'R': {                                                     // REDUCE
                    ValuePtr args = pop(), f = pop();
                    if (f->kind != Value::Kind::global || args->kind != Value::Kind::tuple)
                        fail("REDUCE of something other than a global and a tuple");
                    push(call(f->text, args->items));
                    break;
                }
                case 'b': {  // BUILD
                    ValuePtr state = pop();
                    build(top(), state);
                    break;
                }
                default:
                    fail("pickle opcode 0x" + hex(op) + " is outside what partasm reads");
            }
        }
    }

private:
    ValuePtr make(Value::Kind k) {
        if (arena_.size() > 4000000) fail("pickle has too many objects");
        arena_.push_back(std::make_unique<Value>());
        arena_.back()->kind = k;
        return arena_.back().get();
    }
    [[noreturn]] void fail(const std::string& why) const {
        throw Error(ErrorKind::format, what_ + ": " + why);
    }
    static std::string hex(unsigned v) {
        const char* d = "0123456789abcdef";
        return {d[(v >> 4) & 15], d[v & 15]};
    }
    char byte() {
        if (at_ >= in_.size()) fail("pickle ends early");
        return in_[at_++];
    }
    std::string_view take(std::uint64_t n) {
        if (n > in_.size() - at_) fail("pickle ends early");
        const std::string_view v = in_.substr(at_, n);
        at_ += n;
        return v;
    }
    std::uint64_t le(int n) {
        const std::string_view b = take(n);
        std::uint64_t v = 0;
        for (int k = 0; k < n; ++k) v |= std::uint64_t(static_cast<unsigned char>(b[k])) << (8 * k);
        return v;
    }
    std::uint64_t u8() { return le(1); }
    std::uint64_t u16() { return le(2); }
    std::uint64_t u32() { return le(4); }
    std::uint64_t u64() { return le(8); }
    std::string line() {
        const std::size_t end = in_.find('\n', at_);
        if (end == std::string_view::npos || end - at_ > 256) fail("bad GLOBAL name");
        std::string s(in_.substr(at_, end - at_));
        at_ = end + 1;
        return s;
    }
    ValuePtr integer(long long v) {
        ValuePtr p = make(Value::Kind::integer);
        p->integer = v;
        return p;
    }
    ValuePtr text(Value::Kind k, std::uint64_t n) {
        ValuePtr p = make(k);
        p->text = std::string(take(n));
        return p;
    }
    ValuePtr global(std::string name) {
        ValuePtr p = make(Value::Kind::global);
        p->text = std::move(name);
        return p;
    }
    void push(ValuePtr v) {
        if (stack_.size() > 1000000) fail("pickle stack too deep");
        stack_.push_back(v);
    }
    ValuePtr pop() {
        if (stack_.empty() || stack_.back()->kind == Value::Kind::mark) fail("pickle stack underflow");
        ValuePtr v = stack_.back();
        stack_.pop_back();
        return v;
    }
    ValuePtr& top() {
        if (stack_.empty() || stack_.back()->kind == Value::Kind::mark) fail("pickle stack underflow");
        return stack_.back();
    }
    std::vector<ValuePtr> pop_to_mark() {
        std::size_t m = stack_.size();
        while (m > 0 && stack_[m - 1]->kind != Value::Kind::mark) --m;
        if (m == 0) fail("pickle has no MARK");
        std::vector<ValuePtr> out(stack_.begin() + static_cast<std::ptrdiff_t>(m), stack_.end());
        stack_.resize(m - 1);
        return out;
    }
    ValuePtr list_top() {
        ValuePtr& l = top();
        if (l->kind != Value::Kind::list) fail("APPEND to a non-list");
        return l;
    }
    ValuePtr dict_top() {
        ValuePtr& d = top();
        if (d->kind != Value::Kind::dict) fail("SETITEM on a non-dict");
        return d;
    }
    void set_item(const ValuePtr& d, const ValuePtr& k, const ValuePtr& v) {
        if (k->kind != Value::Kind::string) fail("dict key is not a string");
        for (auto& [key, value] : d->dict)
            if (key == k->text) {
                value = v;
                return;
            }
        d->dict.emplace_back(k->text, v);
    }
    void memo_put(std::uint64_t index) {
        if (index > 1000000) fail("memo index too large");
        memo_[index] = top();
    }
    void memo_get(std::uint64_t index) {
        auto it = memo_.find(index);
        if (it == memo_.end()) fail("memo " + std::to_string(index) + " was never set");
        push(it->second);
    }

    /// A dtype's descr from numpy's type string and byte order ('<', '>', '|', '=').
    std::string descr_of_dtype(const std::string& type, char order) {
        if (type.empty()) fail("empty dtype");
        if (type == "O8" || type == "O4" || type == "O") return "|O";
        if (order == '>') fail("big-endian dtype " + type);
        const char kind = type[0];
        if (kind == 'u' && type == "u1") return "|u1";
        const std::string d = std::string(1, '<') + type;
        if (kind == 'U' || d == "<f4" || d == "<f8" || d == "<i4" || d == "<i8") return d;
        fail("dtype " + type + " is outside what partasm reads");
    }

    ValuePtr call(const std::string& f, const std::vector<ValuePtr>& args) {
        const bool reconstruct = f == "numpy.core.multiarray._reconstruct" ||
                                 f == "numpy._core.multiarray._reconstruct";
        if (reconstruct) {
            // _reconstruct(numpy.ndarray, (0,), b'b'): an empty array that BUILD fills.
            if (args.size() != 3 || args[0]->kind != Value::Kind::global ||
                args[0]->text != "numpy.ndarray")
                fail("unexpected _reconstruct arguments");
            ValuePtr a = make(Value::Kind::array);
            a->pending = true;
            return a;
        }
        if (f == "numpy.dtype") {
            if (args.empty() || args[0]->kind != Value::Kind::string) fail("bad numpy.dtype call");
            ValuePtr d = make(Value::Kind::dtype);
            d->text = descr_of_dtype(args[0]->text, '<');
            d->pending = true;
            d->object = args[0];  // the type string, for BUILD's byte order
            return d;
        }
        if (f == "numpy.ndarray") {
            // ndarray(shape, dtype, buffer): our writer's form.
            if (args.size() != 3 || args[0]->kind != Value::Kind::tuple ||
                args[1]->kind != Value::Kind::string || args[2]->kind != Value::Kind::bytes)
                fail("unexpected numpy.ndarray arguments");
            ValuePtr a = make(Value::Kind::array);
            a->array.shape = shape_of(*args[0]);
            a->array.descr = args[1]->text;
            fill(*a, args[2]->text);
            return a;
        }
        if (f == "numpy.core.numeric._frombuffer" || f == "numpy._core.numeric._frombuffer") {
            // Protocol 5: _frombuffer(buffer, dtype, shape, order).
            if (args.size() != 4 || args[0]->kind != Value::Kind::bytes ||
                args[1]->kind != Value::Kind::dtype || args[1]->pending ||
                args[2]->kind != Value::Kind::tuple || args[3]->kind != Value::Kind::string)
                fail("unexpected _frombuffer arguments");
            if (args[3]->text != "C") fail("Fortran-order arrays are not supported");
            ValuePtr a = make(Value::Kind::array);
            a->array.shape = shape_of(*args[2]);
            a->array.descr = args[1]->text;
            fill(*a, args[0]->text);
            return a;
        }
        if (f == "_codecs.encode") {
            // Protocol 2 has no bytes opcode: bytes are pickled as encode(str, 'latin1').
            if (args.size() != 2 || args[0]->kind != Value::Kind::string ||
                args[1]->kind != Value::Kind::string || args[1]->text != "latin1")
                fail("unexpected _codecs.encode arguments");
            ValuePtr b = make(Value::Kind::bytes);
            b->text = latin1_of_utf8(args[0]->text);
            return b;
        }
        if ((f == "builtins.bytes" || f == "__builtin__.bytes") && args.empty())
            return make(Value::Kind::bytes);  // protocol 2's empty bytes
        if (f == "numpy.array" || f == "numpy.asarray") {
            if (args.empty()) fail("numpy.array without an argument");
            return args[0];  // a copy is the same value here; a dict stays a dict
        }
        fail("pickle calls " + f + ", which partasm does not run");
    }

    /// An array shape from a tuple of non-negative integers.
    std::vector<std::size_t> shape_of(const Value& tuple) {
        std::vector<std::size_t> shape;
        for (const ValuePtr& d : tuple.items) {
            // Below 2^31 a dimension, as the writer's BININT can carry.
            if (d->kind != Value::Kind::integer || d->integer < 0 || d->integer >= (1ll << 31))
                fail("bad array shape");
            shape.push_back(static_cast<std::size_t>(d->integer));
        }
        return shape;
    }

    /// The bytes of a string of code points below 256, given as UTF-8.
    std::string latin1_of_utf8(const std::string& u) {
        std::string out;
        out.reserve(u.size());
        for (std::size_t i = 0; i < u.size(); ++i) {
            const auto c = static_cast<unsigned char>(u[i]);
            if (c < 0x80) {
                out += static_cast<char>(c);
            } else if ((c & 0xe0) == 0xc0 && c <= 0xc3 && i + 1 < u.size()) {
                out += static_cast<char>(((c & 0x03) << 6) |
                                         (static_cast<unsigned char>(u[++i]) & 0x3f));
            } else {
                fail("latin1 string with a code point above 255");
            }
        }
        return out;
    }

    void fill(Value& a, std::string data) {
        double elements = 1;
        for (std::size_t d : a.array.shape) elements *= double(d);
        if (a.array.shape.size() > 16 || elements > double(1ull << 40)) fail("array too large");
        if (a.array.descr == "|O") fail("nested object array");
        const std::size_t need = a.array.element_count() * npy_item_size(a.array.descr, what_);
        if (data.size() != need)
            fail("array data is " + std::to_string(data.size()) + " bytes, its shape needs " +
                 std::to_string(need));
        a.array.data = std::move(data);
    }

    void build(const ValuePtr& obj, const ValuePtr& state) {
        if (!obj->pending || state->kind != Value::Kind::tuple) fail("unexpected BUILD");
        obj->pending = false;
        const auto& s = state->items;
        if (obj->kind == Value::Kind::dtype) {
            // (version, byte order, subdescr, names, fields, elsize, alignment, flags)
            if (s.size() < 2 || s[1]->kind != Value::Kind::string || s[1]->text.size() != 1)
                fail("bad dtype state");
            obj->text = descr_of_dtype(obj->object->text, s[1]->text[0]);
            obj->object = nullptr;
            return;
        }
        // ndarray state: (version, shape, dtype, is_fortran, data)
        if (s.size() != 5 || s[1]->kind != Value::Kind::tuple || s[2]->kind != Value::Kind::dtype ||
            s[2]->pending || s[3]->kind != Value::Kind::integer)
            fail("bad array state");
        if (s[3]->integer != 0) fail("Fortran-order arrays are not supported");
        obj->array.shape = shape_of(*s[1]);
        obj->array.descr = s[2]->text;
        if (obj->array.descr == "|O") {
            // An object array: numpy.save's wrapper of the dict, shape () and one element.
            if (!obj->array.shape.empty() || s[4]->kind != Value::Kind::list ||
                s[4]->items.size() != 1)
                fail("object array other than one 0-d element");
            obj->object = s[4]->items[0];
            return;
        }
        if (s[4]->kind != Value::Kind::bytes) fail("array data is not bytes");
        fill(*obj, s[4]->text);
    }

    std::string_view in_;
    std::string what_;
    std::size_t at_ = 0;
    std::vector<ValuePtr> stack_;
    std::map<std::uint64_t, ValuePtr> memo_;
    std::vector<std::unique_ptr<Value>> arena_;
};

}  // namespace

std::string encode_npy_dict(const NpyDict& dict) {
    std::string out = encode_npy_header("|O", {});
    out += "\x80\x03";  // PROTO 3
    out += "cnumpy\narray\n";
    out += '}';  // EMPTY_DICT
    out += '(';  // MARK
    std::set<std::string> keys;
    for (const auto& [key, array] : dict) {
        PARTASM_ASSERT(keys.insert(key).second, "npy dict: repeated key");
        put_unicode(out, key);
        put_array(out, array);
    }
    out += 'u';     // SETITEMS
    out += '\x85';  // TUPLE1
    out += 'R';     // REDUCE: numpy.array(dict), the 0-d object array numpy.save would write
    out += '.';     // STOP
    return out;
}

NpyDict decode_npy_dict(std::string_view bytes, const std::string& what) {
    const NpyHeader h = decode_npy_header(bytes, what);
    if (h.descr != "|O" || !h.shape.empty())
        throw Error(ErrorKind::format, what + ": not a pickled object (dtype '" + h.descr +
                                           "'); expected numpy.save of a dict");
    Unpickler unpickler(bytes.substr(h.data_offset), what);
    ValuePtr v = unpickler.run();
    if (v->kind == Value::Kind::array && v->object) v = v->object;  // numpy.save's 0-d wrapper
    if (v->kind != Value::Kind::dict)
        throw Error(ErrorKind::format, what + ": the pickled object is not a dict");
    NpyDict out;
    for (const auto& [key, value] : v->dict) {
        if (value->kind != Value::Kind::array || value->pending || value->object)
            throw Error(ErrorKind::format, what + ": '" + key + "' is not a numeric or string array");
        out.emplace_back(key, value->array);
    }
    return out;
}

NpyDict read_npy_dict(const std::string& path) { return decode_npy_dict(read_file(path), path); }

const NpyArray* npy_dict_find(const NpyDict& dict, const std::string& key) {
    for (const auto& [k, a] : dict)
        if (k == key) return &a;
    return nullptr;
}

const NpyArray& npy_dict_at(const NpyDict& dict, const std::string& key, const std::string& what) {
    const NpyArray* a = npy_dict_find(dict, key);
    if (!a) throw Error(ErrorKind::format, what + ": no '" + key + "'");
    return *a;
}

}  // namespace partasm::io
