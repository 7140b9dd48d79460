#include "io/safetensors.h"

#include <gtest/gtest.h>

#include <cstring>

#include "io/error.h"
#include "tests/support/test_support.h"

namespace partasm::io {
namespace {

NamedTensor f32(const std::string& name, std::vector<std::int64_t> shape, float start) {
    NamedTensor t;
    t.name = name;
    t.shape = std::move(shape);
    std::vector<float> v(static_cast<std::size_t>(t.numel()));
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = start + static_cast<float>(i);
    t.bytes.assign(reinterpret_cast<const char*>(v.data()), v.size() * 4);
    return t;
}

SafetensorsFile sample() {
    SafetensorsFile f;
    f.tensors.push_back(f32("b.weight", {2, 3}, 1.0f));
    f.tensors.push_back(f32("a.bias", {3}, -1.0f));
    f.tensors.push_back(f32("scalar", {}, 7.0f));
    NamedTensor i;
    i.name = "steps";
    i.dtype = TensorDType::i64;
    i.shape = {1};
    const std::int64_t v = 42;
    i.bytes.assign(reinterpret_cast<const char*>(&v), 8);
    f.tensors.push_back(i);
    f.metadata["format"] = "test";
    return f;
}

std::string with_header(const std::string& header, const std::string& buffer) {
    std::string out;
    const std::uint64_t n = header.size();
    for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xff));
    return out + header + buffer;
}

void expect_format_error(const std::string& bytes, const std::string& needle) {
    try {
        decode_safetensors(bytes, "x.safetensors");
        FAIL() << "accepted: " << needle;
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format);
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("x.safetensors"), std::string::npos) << e.what();
    }
}

TEST(Safetensors, RoundTripKeepsNamesShapesBytesAndMetadata) {
    const SafetensorsFile f = sample();
    const std::string bytes = encode_safetensors(f);
    // Header length is a multiple of 8 (alignment of the buffer) and the layout is the spec's.
    std::uint64_t n = 0;
    std::memcpy(&n, bytes.data(), 8);
    EXPECT_EQ(n % 8, 0u);
    EXPECT_EQ(bytes[8], '{');
    const SafetensorsFile g = decode_safetensors(bytes);
    ASSERT_EQ(g.tensors.size(), 4u);
    EXPECT_EQ(g.tensors[0].name, "a.bias");  // sorted
    for (const NamedTensor& t : f.tensors) {
        const NamedTensor* u = g.find(t.name);
        ASSERT_NE(u, nullptr) << t.name;
        EXPECT_EQ(u->shape, t.shape);
        EXPECT_EQ(u->dtype, t.dtype);
        EXPECT_EQ(u->bytes, t.bytes);
    }
    EXPECT_EQ(g.metadata.at("format"), "test");
    EXPECT_EQ(encode_safetensors(g), bytes);  // deterministic
}

TEST(Safetensors, ReadsAHandWrittenFileOfAnotherWriter) {
    // What huggingface's writer produces for {"x": F32 [2]} (no padding, no metadata).
    float v[2] = {1.5f, -2.0f};
    const std::string buffer(reinterpret_cast<const char*>(v), 8);
    const SafetensorsFile f = decode_safetensors(
        with_header(R"({"x":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", buffer));
    ASSERT_EQ(f.tensors.size(), 1u);
    EXPECT_EQ(f.tensors[0].bytes, buffer);
}

TEST(Safetensors, RefusesCorruptFiles) {
    const std::string good = encode_safetensors(sample());
    expect_format_error(good.substr(0, 5), "too short");
    expect_format_error(good.substr(0, good.size() - 1), "");
    std::string huge = good;
    huge[7] = '\x7f';
    expect_format_error(huge, "header length");
    std::string longer = good;
    longer[0] = static_cast<char>(longer[0] + 8);
    expect_format_error(longer, "");
    const std::string buf(8, '\0');
    expect_format_error(with_header("[1, 2]  ", buf), "does not start");
    expect_format_error(with_header("{\"a\": 1", buf), "not a JSON object");
    expect_format_error(with_header(std::string(40, '[') + std::string(40, ']'), buf),
                        "does not start");
    expect_format_error(
        with_header("{\"a\":" + std::string(40, '[') + std::string(40, ']') + "}", buf), "nests");
    expect_format_error(
        with_header(R"({"x":{"dtype":"F99","shape":[2],"data_offsets":[0,8]}})", buf),
        "unknown dtype");
    expect_format_error(
        with_header(R"({"x":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", buf), "need");
    expect_format_error(
        with_header(R"({"x":{"dtype":"F32","shape":[-2],"data_offsets":[0,8]}})", buf),
        "non-negative");
    expect_format_error(
        with_header(R"({"x":{"dtype":"F32","shape":[2],"data_offsets":[0,16]}})", buf), "outside");
    expect_format_error(
        with_header(R"({"x":{"dtype":"F32","shape":[2],"data_offsets":[8,0]}})", buf), "outside");
    expect_format_error(
        with_header(R"({"x":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", buf), "cover");
    expect_format_error(
        with_header(
            R"({"x":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},"y":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})",
            buf),
        "overlap");
    expect_format_error(
        with_header(R"({"x":{"dtype":"F32","shape":[4611686018427387904,4],"data_offsets":[0,8]}})",
                    buf),
        "need");
    expect_format_error(with_header(R"({"__metadata__":{"k":1}})", ""), "not a string");
    expect_format_error(with_header(R"({"x":{"dtype":"F32","shape":[2]}})", buf), "data_offsets");
}

TEST(Safetensors, EncoderRefusesInconsistentTensors) {
    SafetensorsFile f = sample();
    f.tensors.push_back(f.tensors[0]);
    EXPECT_THROW(encode_safetensors(f), Error);
    SafetensorsFile g = sample();
    g.tensors[0].bytes.pop_back();
    EXPECT_THROW(encode_safetensors(g), Error);
}

TEST(Safetensors, FileRoundTripIsAtomicAndReadable) {
    test::TempDir dir;
    const std::string path = (dir / "w.safetensors").string();
    write_safetensors(path, sample());
    EXPECT_EQ(read_safetensors(path).tensors.size(), 4u);
    try {
        read_safetensors((dir / "missing.safetensors").string());
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::input);
    }
}

}  // namespace
}  // namespace partasm::io
