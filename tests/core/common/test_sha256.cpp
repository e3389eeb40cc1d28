// SHA-256: the FIPS 180-4 example vectors, and the CPU's SHA instructions (when present) against
// the portable code on every length around the block boundaries and on large buffers.
#include "core/common/Sha256.h"

#include <QtTest>

#include <random>
#include <string>

using namespace gf;

class TestSha256 : public QObject {
    Q_OBJECT
private slots:
    void knownVectors() {
        // FIPS 180-4 / NIST CSRC examples.
        QCOMPARE(sha256Hex(""),
                 std::string("e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"));
        QCOMPARE(sha256Hex("abc"),
                 std::string("ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"));
        QCOMPARE(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
                 std::string("248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"));
        QCOMPARE(sha256Hex(std::string(1000000, 'a')),
                 std::string("cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"));
        QCOMPARE(detail::sha256HexPortable(std::string(1000000, 'a')),
                 std::string("cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"));
    }
    void cpuEqualsPortable() {
        qInfo("SHA instructions used: %s", detail::sha256UsesCpu() ? "yes" : "no");
        std::mt19937 rng(7);
        std::string data(1 << 20, '\0');
        for (char& c : data)
            c = char(rng());
        for (std::size_t n = 0; n <= 300; ++n)
            QCOMPARE(sha256Hex(std::string_view(data).substr(0, n)),
                     detail::sha256HexPortable(std::string_view(data).substr(0, n)));
        for (std::size_t n : {std::size_t(4095), std::size_t(65536), std::size_t(1 << 20)})
            QCOMPARE(sha256Hex(std::string_view(data).substr(0, n)),
                     detail::sha256HexPortable(std::string_view(data).substr(0, n)));
        // Unaligned input.
        QCOMPARE(sha256Hex(std::string_view(data).substr(3, 1000)),
                 detail::sha256HexPortable(std::string_view(data).substr(3, 1000)));
    }
    void fileEqualsBuffer() {
        QTemporaryDir dir;
        const std::string p = (dir.path() + "/f.bin").toStdString();
        std::string data(200003, 'x');
        for (std::size_t i = 0; i < data.size(); ++i)
            data[i] = char(i * 131 + 7);
        {
            QFile f(QString::fromStdString(p));
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write(data.data(), qint64(data.size()));
        }
        QCOMPARE(sha256File(p), detail::sha256HexPortable(data));
    }
};

QTEST_APPLESS_MAIN(TestSha256)
#include "test_sha256.moc"
