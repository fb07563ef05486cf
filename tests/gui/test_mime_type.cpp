// A file manager knows a RingAlign session or journal by its content, whatever
// its name: the shared-mime-info XML the package installs, read by Qt's
// freedesktop MIME database from a data directory made for the test.
#include <QDir>
#include <QFile>
#include <QMimeDatabase>
#include <QTemporaryDir>
#include <QtTest>

class MimeTypeTest : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() {
        QVERIFY(dir_.isValid());
        QVERIFY(QDir(dir_.path()).mkpath("mime/packages"));
        QVERIFY(QFile::copy(RINGALIGN_SOURCE_DIR "/resources/io.github.ringalign.RingAlign.mime.xml",
                            dir_.filePath("mime/packages/io.github.ringalign.RingAlign.xml")));
        // Ours first; the system's database (if any) after it for the parents.
        qputenv("XDG_DATA_DIRS", (dir_.path() + ":/usr/share").toUtf8());
    }

    void sessionAndJournalAreKnownByContent() {
        // Qt takes a lone glob match (*.json) without sniffing, unlike the
        // freedesktop rule GIO follows (tests/packaging/check-deb.sh checks
        // a .json there): here the session has no extension.
        const QString session = write("measured-die-c",
                                      "{\n  \"format\": \"ringalign-session\",\n  \"schema_version\": 1\n}\n");
        const QString journal = write("die-c.json.journal", "{\"format\":\"ringalign-journal\",\"schema_version\":1}\n[0,0.1]\n");
        const QString other = write("other-file", "{\n  \"format\": \"something-else\"\n}\n");
        QMimeDatabase db;
        QCOMPARE(db.mimeTypeForFile(session).name(), QString("application/x-ringalign-session"));
        QCOMPARE(db.mimeTypeForFile(journal).name(), QString("application/x-ringalign-journal"));
        QVERIFY(db.mimeTypeForFile(other).name() != "application/x-ringalign-session");
        QVERIFY(db.mimeTypeForFile(session).comment().contains("RingAlign"));
    }

private:
    QString write(const QString& name, const QByteArray& text) {
        QFile f(dir_.filePath(name));
        if (!f.open(QIODevice::WriteOnly)) return {};
        f.write(text);
        return f.fileName();
    }
    QTemporaryDir dir_;
};

QTEST_GUILESS_MAIN(MimeTypeTest)
#include "test_mime_type.moc"
