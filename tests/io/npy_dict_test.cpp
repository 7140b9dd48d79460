#include "io/npy_dict.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>

#include "io/error.h"
#include "tests/support/test_support.h"

namespace partasm::io {
namespace {

namespace fs = std::filesystem;
using test::TempDir;
using namespace std::string_literals;

bool have_numpy() { return test::run_shell("/usr/bin/python3 -c 'import numpy'").exit_code == 0; }

NpyDict sample_dict() {
    const std::vector<float> f = {1.5f, -2.0f, 3.25f, 0.0f, 5.0f, 6.0f};
    const std::vector<double> d = {0.125, 1e300};
    const std::vector<std::int32_t> i = {1, -7, 2};
    const std::vector<std::int64_t> l = {1ll << 40};
    const std::vector<std::uint8_t> u = {0, 255};
    NpyDict dict;
    dict.emplace_back("f", make_npy_array(f.data(), f.size(), {2, 3}));
    dict.emplace_back("d", make_npy_array(d.data(), d.size(), {2}));
    dict.emplace_back("i", make_npy_array(i.data(), i.size(), {3}));
    dict.emplace_back("l", make_npy_array(l.data(), l.size(), {}));  // a 0-d array
    dict.emplace_back("u", make_npy_array(u.data(), u.size(), {2}));
    dict.emplace_back("empty", make_npy_array(f.data(), 0, {0, 3}));
    dict.emplace_back("s", make_npy_strings({"leg", "", "Sitz\xc3\xa4"}));
    return dict;
}

void expect_equal(const NpyDict& a, const NpyDict& b) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(a[k].first, b[k].first);
        EXPECT_EQ(a[k].second.descr, b[k].second.descr) << a[k].first;
        EXPECT_EQ(a[k].second.shape, b[k].second.shape) << a[k].first;
        EXPECT_EQ(a[k].second.data, b[k].second.data) << a[k].first;
    }
}

TEST(NpyDict, RoundTripsArraysOfEveryDtype) {
    const NpyDict dict = sample_dict();
    const std::string bytes = encode_npy_dict(dict);
    expect_equal(decode_npy_dict(bytes), dict);
    EXPECT_EQ(npy_dict_at(dict, "s", "t").strings(),
              (std::vector<std::string>{"leg", "", "Sitz\xc3\xa4"}));
    EXPECT_EQ(npy_dict_find(dict, "missing"), nullptr);
    EXPECT_THROW(npy_dict_at(dict, "missing", "t"), Error);
    // A plain array file is not a dict.
    const std::vector<float> f = {1.0f};
    EXPECT_THROW(decode_npy_dict(encode_npy(f.data(), 1, {1})), Error);
}

TEST(NpyDict, NumpyLoadsItAsTheDictItHolds) {
    if (!have_numpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy not available";
    TempDir tmp;
    test::write_text(tmp / "d.npy", encode_npy_dict(sample_dict()));
    const std::string script =
        "import numpy as np, sys\n"
        "d = np.load(sys.argv[1], allow_pickle=True).item()\n"
        "assert list(d) == ['f', 'd', 'i', 'l', 'u', 'empty', 's'], list(d)\n"
        "assert d['f'].dtype == np.float32 and d['f'].shape == (2, 3)\n"
        "assert d['f'].tolist() == [[1.5, -2.0, 3.25], [0.0, 5.0, 6.0]]\n"
        "assert d['d'].dtype == np.float64 and d['d'][1] == 1e300\n"
        "assert d['i'].dtype == np.int32 and d['i'].tolist() == [1, -7, 2]\n"
        "assert d['l'].shape == () and int(d['l']) == 2 ** 40\n"
        "assert d['u'].dtype == np.uint8 and d['u'].tolist() == [0, 255]\n"
        "assert d['empty'].shape == (0, 3)\n"
        "assert d['s'].tolist() == ['leg', '', 'Sitz\\u00e4'], d['s']\n"
        "d['f'][0, 0] = 9  # writable copies, not views of the pickle's bytes\n";
    const auto py = test::run_shell("/usr/bin/python3 -c " + test::shell_quote(script) + " " +
                                    test::shell_quote((tmp / "d.npy").string()));
    EXPECT_EQ(py.exit_code, 0) << py.err;
}

TEST(NpyDict, ReadsWhatNumpySaveWritesWithEveryPickleProtocol) {
    if (!have_numpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy not available";
    TempDir tmp;
    // numpy.save itself (protocol 3), and the same object pickled with protocols 2, 4 and 5
    // behind numpy's own header (memo opcodes, STACK_GLOBAL, FRAME, SHORT_BINUNICODE ...).
    const std::string script =
        "import numpy as np, pickle, sys, os\n"
        "d = {'part_pcs': np.arange(24, dtype=np.float32).reshape(2, 4, 3),\n"
        "     'geo_part_ids': np.array([1, 1], dtype=np.int64),\n"
        "     'sym': np.zeros((2, 3)), 'names': np.array(['a', 'bc'])}\n"
        "np.save(os.path.join(sys.argv[1], 'save.npy'), d)\n"
        "for p in (2, 4, 5):\n"
        "    with open(os.path.join(sys.argv[1], 'p%d.npy' % p), 'wb') as f:\n"
        "        np.lib.format.write_array_header_1_0(\n"
        "            f, {'descr': '|O', 'fortran_order': False, 'shape': ()})\n"
        "        pickle.dump(np.array(d), f, protocol=p)\n";
    const auto py = test::run_shell("/usr/bin/python3 -c " + test::shell_quote(script) + " " +
                                    test::shell_quote(tmp.path().string()));
    ASSERT_EQ(py.exit_code, 0) << py.err;
    for (const char* name : {"save.npy", "p2.npy", "p4.npy", "p5.npy"}) {
        SCOPED_TRACE(name);
        const NpyDict d = read_npy_dict((tmp / name).string());
        ASSERT_EQ(d.size(), 4u);
        const NpyArray& pcs = npy_dict_at(d, "part_pcs", name);
        EXPECT_EQ(pcs.shape, (std::vector<std::size_t>{2, 4, 3}));
        const std::vector<float> v = pcs.values<float>();
        EXPECT_EQ(v[23], 23.0f);
        EXPECT_EQ(npy_dict_at(d, "geo_part_ids", name).values<std::int64_t>(),
                  (std::vector<std::int64_t>{1, 1}));
        EXPECT_EQ(npy_dict_at(d, "sym", name).descr, "<f8");
        EXPECT_EQ(npy_dict_at(d, "names", name).strings(), (std::vector<std::string>{"a", "bc"}));
    }
}

TEST(NpyDict, RunsNothingAndRefusesWhatItDoesNotKnowWithoutCrashing) {
    const std::string header = encode_npy_header("|O", {});
    // pickle.dumps(os.system('true'))-like: a global outside numpy.
    try {
        decode_npy_dict(header + "\x80\x03" "cposix\nsystem\nX\x04\x00\x00\x00true\x85R."s,
                        "evil.npy");
        ADD_FAILURE() << "called posix.system";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format);
        EXPECT_NE(std::string(e.what()).find("evil.npy: pickle calls posix.system"),
                  std::string::npos)
            << e.what();
    }
    // A list appended to itself through the memo (a cycle), then not a dict.
    EXPECT_THROW(decode_npy_dict(header + "\x80\x03]q\x00h\x00" "a."s), Error);
    // Unknown opcode, stack underflow, missing STOP, a non-dict.
    for (const std::string& body :
         {std::string("\x80\x03Z."), std::string("\x80\x03u."), std::string("\x80\x03}"),
          std::string("\x80\x03K\x05."), std::string("\x80\x03(t.")})
        EXPECT_THROW(decode_npy_dict(header + body), Error) << body;
    // Every truncation of a valid file is an Error, never a crash.
    const std::string good = encode_npy_dict(sample_dict());
    for (std::size_t n = 0; n < good.size(); n += 7)
        EXPECT_THROW(decode_npy_dict(good.substr(0, n)), Error) << n;
}

}  // namespace
}  // namespace partasm::io
