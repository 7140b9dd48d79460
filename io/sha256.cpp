// SHA-256 through OpenSSL's EVP digest interface.
#include "io/sha256.h"

#include <openssl/evp.h>

#include <fstream>

#include "io/error.h"

namespace partasm::io {

namespace {

struct DigestContext {
    EVP_MD_CTX* ctx = EVP_MD_CTX_new();
    DigestContext() {
        if (!ctx || EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr) != 1)
            throw Error(ErrorKind::output, "sha256: OpenSSL digest unavailable");
    }
    ~DigestContext() { EVP_MD_CTX_free(ctx); }
    DigestContext(const DigestContext&) = delete;
    DigestContext& operator=(const DigestContext&) = delete;
    void update(const void* p, std::size_t n) { EVP_DigestUpdate(ctx, p, n); }
    std::string hex() {
        unsigned char md[EVP_MAX_MD_SIZE];
        unsigned int len = 0;
        EVP_DigestFinal_ex(ctx, md, &len);
        static const char* digits = "0123456789abcdef";
        std::string out;
        for (unsigned int i = 0; i < len; ++i) {
            out += digits[md[i] >> 4];
            out += digits[md[i] & 15];
        }
        return out;
    }
};

}  // namespace

std::string sha256_hex(std::string_view bytes) {
    DigestContext d;
    d.update(bytes.data(), bytes.size());
    return d.hex();
}

std::string sha256_files(const std::vector<std::string>& paths) {
    DigestContext d;
    std::vector<char> buf(1 << 16);
    for (const std::string& path : paths) {
        std::ifstream f(path, std::ios::binary);
        if (!f) throw Error(ErrorKind::input, path + ": cannot open");
        while (f) {
            f.read(buf.data(), static_cast<std::streamsize>(buf.size()));
            d.update(buf.data(), static_cast<std::size_t>(f.gcount()));
        }
        if (f.bad()) throw Error(ErrorKind::input, path + ": read error");
    }
    return d.hex();
}

}  // namespace partasm::io
