-- Lug names are unique regardless of case: `name_key` is the lowercase of the NFC name, computed
-- by src/store/lugs.rs (`name_key`) on insert, under a unique index. Existing rows are back-filled
-- here with lower(), which lowers ASCII only under the C locale (and normalize() would need a
-- UTF8 database); Store::open re-keys non-ASCII names with the Unicode rule right after. On a
-- collision between existing rows the oldest keeps the key and the others get `key#id` (twice,
-- should `key#id` itself be another row's name), so this never fails. NULL (a row written by an
-- older version) is re-keyed at the next open too.
ALTER TABLE lugs ADD COLUMN name_key TEXT;

UPDATE lugs SET name_key = lower(name);

UPDATE lugs SET name_key = name_key || '#' || id
 WHERE EXISTS (SELECT 1 FROM lugs AS older
                WHERE older.name_key = lugs.name_key AND older.id < lugs.id);

UPDATE lugs SET name_key = name_key || '#' || id
 WHERE EXISTS (SELECT 1 FROM lugs AS older
                WHERE older.name_key = lugs.name_key AND older.id < lugs.id);

CREATE UNIQUE INDEX lugs_by_name_key ON lugs (name_key);
